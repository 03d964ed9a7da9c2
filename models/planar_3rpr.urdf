<?xml version='1.0' encoding='utf-8'?>
<robot name="planar_3rpr">
  <!-- planar 3-RPR: R=0.5 m, r=0.15 m, twist=1.22173 rad, actuator 1e+06 N/m, leg spring diagonal 4e+07 2e+06 1e+06 3000 2000 5000; written by scripts/make_3rpr.py -->
  <link name="base">
    <visual name="base_plate">
      <geometry>
        <cylinder radius="0.575" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.03" rpy="0.0 -0.0 0.0"/>
      <material name="grey">
        <color rgba="0.5 0.5 0.55 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg1_base"/>
  <link name="leg1_cylinder"/>
  <link name="leg1_rod">
    <visual name="leg1_rod">
      <geometry>
        <cylinder radius="0.01" length="0.47031582846120507"/>
      </geometry>
      <origin xyz="0.23515791423060253 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg1_head"/>
  <link name="leg1_tip">
    <visual name="platform_plate">
      <geometry>
        <cylinder radius="0.18" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="blue">
        <color rgba="0.2 0.35 0.8 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg2_base"/>
  <link name="leg2_cylinder"/>
  <link name="leg2_rod">
    <visual name="leg2_rod">
      <geometry>
        <cylinder radius="0.01" length="0.470315828461205"/>
      </geometry>
      <origin xyz="0.2351579142306025 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg2_head"/>
  <link name="leg2_tip"/>
  <link name="leg3_base"/>
  <link name="leg3_cylinder"/>
  <link name="leg3_rod">
    <visual name="leg3_rod">
      <geometry>
        <cylinder radius="0.01" length="0.470315828461205"/>
      </geometry>
      <origin xyz="0.2351579142306025 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg3_head"/>
  <link name="leg3_tip"/>
  <joint name="leg1_mount" type="fixed">
    <parent link="base"/>
    <child link="leg1_base"/>
    <origin xyz="3.061616997868383e-17 0.5 0.0" rpy="0.0 -0.0 -1.8751750442886013"/>
  </joint>
  <joint name="leg1_r1" type="revolute">
    <parent link="leg1_base"/>
    <child link="leg1_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.1" upper="3.1"/>
  </joint>
  <joint name="leg1_act" type="prismatic">
    <parent link="leg1_cylinder"/>
    <child link="leg1_rod"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.2" upper="0.2"/>
  </joint>
  <joint name="leg1_r2" type="revolute">
    <parent link="leg1_rod"/>
    <child link="leg1_head"/>
    <origin xyz="0.47031582846120507 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.1" upper="3.1"/>
  </joint>
  <joint name="leg1_tip_joint" type="fixed">
    <parent link="leg1_head"/>
    <child link="leg1_tip"/>
    <origin xyz="0.006700839220607094 0.14985025443334948 0.0" rpy="0.0 -0.0 1.8751750442886013"/>
  </joint>
  <joint name="leg2_mount" type="fixed">
    <parent link="base"/>
    <child link="leg2_base"/>
    <origin xyz="-0.4330127018922193 -0.25000000000000006 0.0" rpy="0.0 -0.0 0.2192200581045945"/>
  </joint>
  <joint name="leg2_r1" type="revolute">
    <parent link="leg2_base"/>
    <child link="leg2_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.1" upper="3.1"/>
  </joint>
  <joint name="leg2_act" type="prismatic">
    <parent link="leg2_cylinder"/>
    <child link="leg2_rod"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.2" upper="0.2"/>
  </joint>
  <joint name="leg2_r2" type="revolute">
    <parent link="leg2_rod"/>
    <child link="leg2_head"/>
    <origin xyz="0.470315828461205 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.1" upper="3.1"/>
  </joint>
  <joint name="leg2_tip_joint" type="fixed">
    <parent link="leg2_head"/>
    <child link="leg2_tip"/>
    <origin xyz="0.006700839220607156 0.14985025443334948 0.0" rpy="0.0 -0.0 -0.2192200581045945"/>
  </joint>
  <joint name="leg3_mount" type="fixed">
    <parent link="base"/>
    <child link="leg3_base"/>
    <origin xyz="0.4330127018922192 -0.2500000000000002 0.0" rpy="0.0 -0.0 2.3136151604977893"/>
  </joint>
  <joint name="leg3_r1" type="revolute">
    <parent link="leg3_base"/>
    <child link="leg3_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.1" upper="3.1"/>
  </joint>
  <joint name="leg3_act" type="prismatic">
    <parent link="leg3_cylinder"/>
    <child link="leg3_rod"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.2" upper="0.2"/>
  </joint>
  <joint name="leg3_r2" type="revolute">
    <parent link="leg3_rod"/>
    <child link="leg3_head"/>
    <origin xyz="0.470315828461205 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.1" upper="3.1"/>
  </joint>
  <joint name="leg3_tip_joint" type="fixed">
    <parent link="leg3_head"/>
    <child link="leg3_tip"/>
    <origin xyz="0.006700839220607156 0.14985025443334946 0.0" rpy="0.0 -0.0 -2.3136151604977893"/>
  </joint>
  <stiffpin version="1">
    <joint name="leg1_act" stiffness="1000000.0"/>
    <joint name="leg1_r1" passive="true"/>
    <joint name="leg1_r2" passive="true"/>
    <spring name="leg1_flex" link="leg1_rod">
      <origin xyz="0.23515791423060253 0 0" rpy="0 0 0"/>
      <stiffness diagonal="40000000 2000000 1000000 3000 2000 5000"/>
    </spring>
    <joint name="leg2_act" stiffness="1000000.0"/>
    <joint name="leg2_r1" passive="true"/>
    <joint name="leg2_r2" passive="true"/>
    <spring name="leg2_flex" link="leg2_rod">
      <origin xyz="0.2351579142306025 0 0" rpy="0 0 0"/>
      <stiffness diagonal="40000000 2000000 1000000 3000 2000 5000"/>
    </spring>
    <joint name="leg3_act" stiffness="1000000.0"/>
    <joint name="leg3_r1" passive="true"/>
    <joint name="leg3_r2" passive="true"/>
    <spring name="leg3_flex" link="leg3_rod">
      <origin xyz="0.2351579142306025 0 0" rpy="0 0 0"/>
      <stiffness diagonal="40000000 2000000 1000000 3000 2000 5000"/>
    </spring>
    <platform name="platform">
      <leg tip="leg1_tip"/>
      <leg tip="leg2_tip"/>
      <leg tip="leg3_tip"/>
    </platform>
    <endpoint frame="leg1_tip"/>
  </stiffpin>
</robot>
