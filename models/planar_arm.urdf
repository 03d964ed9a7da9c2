<?xml version="1.0"?>
<!--
  A two-link arm whose numbers a reader can follow by hand.

  shoulder (z axis, at the base) -> upper arm 0.5 m along x -> elbow (z axis) -> forearm 0.4 m
  along x -> tool0. Springs: shoulder 2e4 N·m/rad and elbow 1e4 N·m/rad (harmonic drives of a
  light arm), and the forearm as a 6-D spring at its middle: a steel tube of 40 mm outer and
  34 mm inner diameter, 0.4 m long, whose cantilever stiffness gives roughly the diagonal below
  (axial 1.3e8 N/m, bending 1.5e6 N/m, torsion 3.8e3 N·m/rad, bending rotations 5e3 N·m/rad).
  At shoulder = elbow = 0 (arm along x) a force F along y at the tool, in the arm's plane and
  across it, bends the arm through dy_joint = F (0.9^2/2e4 + 0.4^2/1e4) from the joints alone:
  0.0565 mm per newton; the forearm spring adds F (1/1.5e6 + 0.2^2/5e3), 0.0087 mm per newton.
  A vertical force (along z) meets only the forearm spring, as the joints turn about z:
  dz = F (1/1.5e6 + 0.2^2/5e3), 0.0087 mm per newton.
-->
<robot name="planar_arm">
  <link name="base">
    <visual><geometry><cylinder radius="0.06" length="0.1"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper_arm"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="200" velocity="2"/>
  </joint>
  <link name="upper_arm">
    <visual><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.5"/></geometry><material name="orange"><color rgba="0.9 0.5 0.1 1"/></material></visual>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="100" velocity="2"/>
  </joint>
  <link name="forearm">
    <visual><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.02" length="0.4"/></geometry><material name="blue"><color rgba="0.2 0.4 0.9 1"/></material></visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/><child link="tool0"/>
    <origin xyz="0.4 0 0"/>
  </joint>
  <link name="tool0"/>

  <stiffpin version="1">
    <joint name="shoulder" stiffness="2.0e4"/>
    <joint name="elbow" stiffness="1.0e4"/>
    <spring name="forearm_flex" link="forearm">
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <stiffness diagonal="1.3e8 1.5e6 1.5e6 3.8e3 5.0e3 5.0e3"/>
    </spring>
    <endpoint frame="tool0"/>
  </stiffpin>
</robot>
