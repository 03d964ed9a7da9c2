<?xml version='1.0' encoding='utf-8'?>
<robot name="gough_b">
  <!-- Stewart-Gough platform, case B of Klimchik et al. 2012: R=0.6 m, r=0.3 m, h=0.8 m, actuator 2e+06 N/m, leg spring diagonal 5e+07 5e+07 1e+08 20000 20000 10000; written by scripts/make_gough.py -->
  <link name="base">
    <visual name="base_plate">
      <geometry>
        <cylinder radius="0.66" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.01" rpy="0.0 -0.0 0.0"/>
      <material name="grey">
        <color rgba="0.5 0.5 0.55 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg1_base"/>
  <link name="leg1_cross"/>
  <link name="leg1_cylinder">
    <visual name="leg1_cylinder">
      <geometry>
        <cylinder radius="0.012" length="0.9539392014169457"/>
      </geometry>
      <origin xyz="0.0 0.0 0.47696960070847283" rpy="0.0 -0.0 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg1_ball_a"/>
  <link name="leg1_ball_b"/>
  <link name="leg1_head"/>
  <link name="leg1_tip">
    <visual name="platform_plate">
      <geometry>
        <cylinder radius="0.345" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="blue">
        <color rgba="0.2 0.35 0.8 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg1_upper"/>
  <link name="leg2_base"/>
  <link name="leg2_cross"/>
  <link name="leg2_cylinder">
    <visual name="leg2_cylinder">
      <geometry>
        <cylinder radius="0.012" length="0.9539392014169457"/>
      </geometry>
      <origin xyz="0.0 0.0 0.47696960070847283" rpy="0.0 -0.0 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg2_ball_a"/>
  <link name="leg2_ball_b"/>
  <link name="leg2_head"/>
  <link name="leg2_tip"/>
  <link name="leg2_upper"/>
  <link name="leg3_base"/>
  <link name="leg3_cross"/>
  <link name="leg3_cylinder">
    <visual name="leg3_cylinder">
      <geometry>
        <cylinder radius="0.012" length="0.9539392014169457"/>
      </geometry>
      <origin xyz="0.0 0.0 0.47696960070847283" rpy="0.0 -0.0 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg3_ball_a"/>
  <link name="leg3_ball_b"/>
  <link name="leg3_head"/>
  <link name="leg3_tip"/>
  <link name="leg3_upper"/>
  <link name="leg4_base"/>
  <link name="leg4_cross"/>
  <link name="leg4_cylinder">
    <visual name="leg4_cylinder">
      <geometry>
        <cylinder radius="0.012" length="0.9539392014169458"/>
      </geometry>
      <origin xyz="0.0 0.0 0.4769696007084729" rpy="0.0 -0.0 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg4_ball_a"/>
  <link name="leg4_ball_b"/>
  <link name="leg4_head"/>
  <link name="leg4_tip"/>
  <link name="leg4_upper"/>
  <link name="leg5_base"/>
  <link name="leg5_cross"/>
  <link name="leg5_cylinder">
    <visual name="leg5_cylinder">
      <geometry>
        <cylinder radius="0.012" length="0.9539392014169457"/>
      </geometry>
      <origin xyz="0.0 0.0 0.47696960070847283" rpy="0.0 -0.0 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg5_ball_a"/>
  <link name="leg5_ball_b"/>
  <link name="leg5_head"/>
  <link name="leg5_tip"/>
  <link name="leg5_upper"/>
  <link name="leg6_base"/>
  <link name="leg6_cross"/>
  <link name="leg6_cylinder">
    <visual name="leg6_cylinder">
      <geometry>
        <cylinder radius="0.012" length="0.9539392014169457"/>
      </geometry>
      <origin xyz="0.0 0.0 0.47696960070847283" rpy="0.0 -0.0 0.0"/>
      <material name="steel">
        <color rgba="0.7 0.72 0.75 1.0"/>
      </material>
    </visual>
  </link>
  <link name="leg6_ball_a"/>
  <link name="leg6_ball_b"/>
  <link name="leg6_head"/>
  <link name="leg6_tip"/>
  <link name="leg6_upper"/>
  <joint name="leg1_mount" type="fixed">
    <parent link="base"/>
    <child link="leg1_base"/>
    <origin xyz="0.6 0.0 0.0" rpy="0.5760370463473174 -0.0 -1.0471975511965979"/>
  </joint>
  <joint name="leg1_u1" type="revolute">
    <parent link="leg1_base"/>
    <child link="leg1_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg1_u2" type="revolute">
    <parent link="leg1_cross"/>
    <child link="leg1_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg1_act" type="prismatic">
    <parent link="leg1_cylinder"/>
    <child link="leg1_upper"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.4" upper="0.4"/>
  </joint>
  <joint name="leg1_s1" type="revolute">
    <parent link="leg1_upper"/>
    <child link="leg1_ball_a"/>
    <origin xyz="0.0 0.0 0.9539392014169457" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg1_s2" type="revolute">
    <parent link="leg1_ball_a"/>
    <child link="leg1_ball_b"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg1_s3" type="revolute">
    <parent link="leg1_ball_b"/>
    <child link="leg1_head"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.2" upper="3.2"/>
  </joint>
  <joint name="leg1_tip_joint" type="fixed">
    <parent link="leg1_head"/>
    <child link="leg1_tip"/>
    <origin xyz="-0.3 -2.6778434884086294e-17 3.0004130926497575e-17" rpy="-0.3140143835824902 0.4912497054066426 0.9678666716361618"/>
  </joint>
  <joint name="leg2_mount" type="fixed">
    <parent link="base"/>
    <child link="leg2_base"/>
    <origin xyz="0.6 0.0 0.0" rpy="0.5760370463473174 -0.0 -2.0943951023931957"/>
  </joint>
  <joint name="leg2_u1" type="revolute">
    <parent link="leg2_base"/>
    <child link="leg2_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg2_u2" type="revolute">
    <parent link="leg2_cross"/>
    <child link="leg2_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg2_act" type="prismatic">
    <parent link="leg2_cylinder"/>
    <child link="leg2_upper"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.4" upper="0.4"/>
  </joint>
  <joint name="leg2_s1" type="revolute">
    <parent link="leg2_upper"/>
    <child link="leg2_ball_a"/>
    <origin xyz="0.0 0.0 0.9539392014169457" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg2_s2" type="revolute">
    <parent link="leg2_ball_a"/>
    <child link="leg2_ball_b"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg2_s3" type="revolute">
    <parent link="leg2_ball_b"/>
    <child link="leg2_head"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.2" upper="3.2"/>
  </joint>
  <joint name="leg2_tip_joint" type="fixed">
    <parent link="leg2_head"/>
    <child link="leg2_tip"/>
    <origin xyz="0.3 -2.6778434884086294e-17 3.0004130926497575e-17" rpy="0.3140143835824902 0.4912497054066426 2.1737259819536314"/>
  </joint>
  <joint name="leg3_mount" type="fixed">
    <parent link="base"/>
    <child link="leg3_base"/>
    <origin xyz="-0.2999999999999999 0.5196152422706632 0.0" rpy="0.5760370463473173 0.0 1.0471975511965976"/>
  </joint>
  <joint name="leg3_u1" type="revolute">
    <parent link="leg3_base"/>
    <child link="leg3_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg3_u2" type="revolute">
    <parent link="leg3_cross"/>
    <child link="leg3_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg3_act" type="prismatic">
    <parent link="leg3_cylinder"/>
    <child link="leg3_upper"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.4" upper="0.4"/>
  </joint>
  <joint name="leg3_s1" type="revolute">
    <parent link="leg3_upper"/>
    <child link="leg3_ball_a"/>
    <origin xyz="0.0 0.0 0.9539392014169457" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg3_s2" type="revolute">
    <parent link="leg3_ball_a"/>
    <child link="leg3_ball_b"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg3_s3" type="revolute">
    <parent link="leg3_ball_b"/>
    <child link="leg3_head"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.2" upper="3.2"/>
  </joint>
  <joint name="leg3_tip_joint" type="fixed">
    <parent link="leg3_head"/>
    <child link="leg3_tip"/>
    <origin xyz="-0.3 -1.648822555954389e-17 1.2718097177070341e-17" rpy="-0.3140143835824903 -0.4912497054066424 -0.9678666716361616"/>
  </joint>
  <joint name="leg4_mount" type="fixed">
    <parent link="base"/>
    <child link="leg4_base"/>
    <origin xyz="-0.2999999999999999 0.5196152422706632 0.0" rpy="0.5760370463473174 -0.0 -2.1366252070928485e-16"/>
  </joint>
  <joint name="leg4_u1" type="revolute">
    <parent link="leg4_base"/>
    <child link="leg4_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg4_u2" type="revolute">
    <parent link="leg4_cross"/>
    <child link="leg4_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg4_act" type="prismatic">
    <parent link="leg4_cylinder"/>
    <child link="leg4_upper"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.4" upper="0.4"/>
  </joint>
  <joint name="leg4_s1" type="revolute">
    <parent link="leg4_upper"/>
    <child link="leg4_ball_a"/>
    <origin xyz="0.0 0.0 0.9539392014169458" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg4_s2" type="revolute">
    <parent link="leg4_ball_a"/>
    <child link="leg4_ball_b"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg4_s3" type="revolute">
    <parent link="leg4_ball_b"/>
    <child link="leg4_head"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.2" upper="3.2"/>
  </joint>
  <joint name="leg4_tip_joint" type="fixed">
    <parent link="leg4_head"/>
    <child link="leg4_tip"/>
    <origin xyz="0.3 2.2944315275209395e-17 -1.4902769925578015e-17" rpy="-0.5760370463473174 1.1638299620940964e-16 1.791833445082609e-16"/>
  </joint>
  <joint name="leg5_mount" type="fixed">
    <parent link="base"/>
    <child link="leg5_base"/>
    <origin xyz="-0.30000000000000027 -0.519615242270663 0.0" rpy="0.5760370463473172 -0.0 3.1415926535897927"/>
  </joint>
  <joint name="leg5_u1" type="revolute">
    <parent link="leg5_base"/>
    <child link="leg5_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg5_u2" type="revolute">
    <parent link="leg5_cross"/>
    <child link="leg5_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg5_act" type="prismatic">
    <parent link="leg5_cylinder"/>
    <child link="leg5_upper"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.4" upper="0.4"/>
  </joint>
  <joint name="leg5_s1" type="revolute">
    <parent link="leg5_upper"/>
    <child link="leg5_ball_a"/>
    <origin xyz="0.0 0.0 0.9539392014169457" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg5_s2" type="revolute">
    <parent link="leg5_ball_a"/>
    <child link="leg5_ball_b"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg5_s3" type="revolute">
    <parent link="leg5_ball_b"/>
    <child link="leg5_head"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.2" upper="3.2"/>
  </joint>
  <joint name="leg5_tip_joint" type="fixed">
    <parent link="leg5_head"/>
    <child link="leg5_tip"/>
    <origin xyz="-0.3 -1.035768203039269e-16 6.727511821981238e-17" rpy="0.5760370463473172 -2.9095749052352414e-16 -3.1415926535897927"/>
  </joint>
  <joint name="leg6_mount" type="fixed">
    <parent link="base"/>
    <child link="leg6_base"/>
    <origin xyz="-0.30000000000000027 -0.519615242270663 0.0" rpy="0.5760370463473174 -0.0 2.094395102393195"/>
  </joint>
  <joint name="leg6_u1" type="revolute">
    <parent link="leg6_base"/>
    <child link="leg6_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg6_u2" type="revolute">
    <parent link="leg6_cross"/>
    <child link="leg6_cylinder"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg6_act" type="prismatic">
    <parent link="leg6_cylinder"/>
    <child link="leg6_upper"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="0.5" lower="-0.4" upper="0.4"/>
  </joint>
  <joint name="leg6_s1" type="revolute">
    <parent link="leg6_upper"/>
    <child link="leg6_ball_a"/>
    <origin xyz="0.0 0.0 0.9539392014169457" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg6_s2" type="revolute">
    <parent link="leg6_ball_a"/>
    <child link="leg6_ball_b"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="0.0" velocity="10.0" lower="-1.5" upper="1.5"/>
  </joint>
  <joint name="leg6_s3" type="revolute">
    <parent link="leg6_ball_b"/>
    <child link="leg6_head"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="10.0" lower="-3.2" upper="3.2"/>
  </joint>
  <joint name="leg6_tip_joint" type="fixed">
    <parent link="leg6_head"/>
    <child link="leg6_tip"/>
    <origin xyz="0.3 -5.814153298274727e-17 3.968869252246572e-17" rpy="0.31401438358248995 -0.49124970540664276 -2.173725981953631"/>
  </joint>
  <stiffpin version="1">
    <joint name="leg1_act" stiffness="2000000.0"/>
    <joint name="leg1_u1" passive="true"/>
    <joint name="leg1_u2" passive="true"/>
    <joint name="leg1_s1" passive="true"/>
    <joint name="leg1_s2" passive="true"/>
    <joint name="leg1_s3" passive="true"/>
    <spring name="leg1_flex" link="leg1_upper">
      <origin xyz="0 0 0.47696960070847283" rpy="0 0 0"/>
      <stiffness diagonal="50000000 50000000 100000000 20000 20000 10000"/>
    </spring>
    <joint name="leg2_act" stiffness="2000000.0"/>
    <joint name="leg2_u1" passive="true"/>
    <joint name="leg2_u2" passive="true"/>
    <joint name="leg2_s1" passive="true"/>
    <joint name="leg2_s2" passive="true"/>
    <joint name="leg2_s3" passive="true"/>
    <spring name="leg2_flex" link="leg2_upper">
      <origin xyz="0 0 0.47696960070847283" rpy="0 0 0"/>
      <stiffness diagonal="50000000 50000000 100000000 20000 20000 10000"/>
    </spring>
    <joint name="leg3_act" stiffness="2000000.0"/>
    <joint name="leg3_u1" passive="true"/>
    <joint name="leg3_u2" passive="true"/>
    <joint name="leg3_s1" passive="true"/>
    <joint name="leg3_s2" passive="true"/>
    <joint name="leg3_s3" passive="true"/>
    <spring name="leg3_flex" link="leg3_upper">
      <origin xyz="0 0 0.47696960070847283" rpy="0 0 0"/>
      <stiffness diagonal="50000000 50000000 100000000 20000 20000 10000"/>
    </spring>
    <joint name="leg4_act" stiffness="2000000.0"/>
    <joint name="leg4_u1" passive="true"/>
    <joint name="leg4_u2" passive="true"/>
    <joint name="leg4_s1" passive="true"/>
    <joint name="leg4_s2" passive="true"/>
    <joint name="leg4_s3" passive="true"/>
    <spring name="leg4_flex" link="leg4_upper">
      <origin xyz="0 0 0.47696960070847289" rpy="0 0 0"/>
      <stiffness diagonal="50000000 50000000 100000000 20000 20000 10000"/>
    </spring>
    <joint name="leg5_act" stiffness="2000000.0"/>
    <joint name="leg5_u1" passive="true"/>
    <joint name="leg5_u2" passive="true"/>
    <joint name="leg5_s1" passive="true"/>
    <joint name="leg5_s2" passive="true"/>
    <joint name="leg5_s3" passive="true"/>
    <spring name="leg5_flex" link="leg5_upper">
      <origin xyz="0 0 0.47696960070847283" rpy="0 0 0"/>
      <stiffness diagonal="50000000 50000000 100000000 20000 20000 10000"/>
    </spring>
    <joint name="leg6_act" stiffness="2000000.0"/>
    <joint name="leg6_u1" passive="true"/>
    <joint name="leg6_u2" passive="true"/>
    <joint name="leg6_s1" passive="true"/>
    <joint name="leg6_s2" passive="true"/>
    <joint name="leg6_s3" passive="true"/>
    <spring name="leg6_flex" link="leg6_upper">
      <origin xyz="0 0 0.47696960070847283" rpy="0 0 0"/>
      <stiffness diagonal="50000000 50000000 100000000 20000 20000 10000"/>
    </spring>
    <platform name="platform">
      <leg tip="leg1_tip"/>
      <leg tip="leg2_tip"/>
      <leg tip="leg3_tip"/>
      <leg tip="leg4_tip"/>
      <leg tip="leg5_tip"/>
      <leg tip="leg6_tip"/>
    </platform>
    <endpoint frame="leg1_tip"/>
  </stiffpin>
</robot>
