<?xml version="1.0"?>
<robot name="ups8">
  <!--
An 8-UPS platform: a Gough-Stewart platform with two legs more than its six degrees of freedom
(redundantly actuated), its eight legs in four crossing pairs.

Source: redundantly actuated hexapods (Merlet, *Parallel Robots*, 2006, &#167;2.4: more legs than
degrees of freedom, to stiffen the platform and remove singularities; the 8-leg "octapod"
layouts). Geometry here: base joints in pairs about 0&#176;, 90&#176;, 180&#176;, 270&#176; (&#177;20&#176;) at radius 0.6 m,
platform joints in pairs about 45&#176;, 135&#176;, 225&#176;, 315&#176; (&#177;15&#176;) at radius 0.3 m, the platform at
height 0.8 m at the URDF's zero; each base pair reaches the two nearest platform pairs, so
neighbouring legs cross.

Assumptions: universal joints (axes x, y) at the base, spherical joints (x, y, z) at the
platform, all passive; actuators axial springs of 1e6 N/m; no link springs.

Known: every leg's stiffness is k u u&#7488; along its line, so the platform's is the sum of eight
such terms (rank 6 away from singular poses; the eight lines span every wrench); with more legs
than degrees of freedom, closing the chains is over-determined and every leg carries load.
-->
  <link name="base"/>
  <link name="leg1_u1_link"/>
  <joint name="leg1_u1" type="revolute">
    <parent link="base"/>
    <child link="leg1_u1_link"/>
    <origin xyz="0.56381557247154501 -0.20521208599540122 0" rpy="-0.073674605906474094 -0.36146796579376017 0.026096174741070181"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg1_cylinder"/>
  <joint name="leg1_u2" type="revolute">
    <parent link="leg1_u1_link"/>
    <child link="leg1_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg1_rod"/>
  <joint name="leg1_act" type="prismatic">
    <parent link="leg1_cylinder"/>
    <child link="leg1_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg1_s1_link"/>
  <joint name="leg1_s1" type="revolute">
    <parent link="leg1_rod"/>
    <child link="leg1_s1_link"/>
    <origin xyz="0 0 0.8575950145118646" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg1_s2_link"/>
  <joint name="leg1_s2" type="revolute">
    <parent link="leg1_s1_link"/>
    <child link="leg1_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg1_ball"/>
  <joint name="leg1_s3" type="revolute">
    <parent link="leg1_s2_link"/>
    <child link="leg1_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg1_tip"/>
  <joint name="leg1_fix" type="fixed">
    <parent link="leg1_ball"/>
    <child link="leg1_tip"/>
    <origin xyz="-0.23927471238424466 0.14964403971861073 0.1017559501460816" rpy="0.068905844639120334 0.36236746217196225 3.710399534322114e-18"/>
  </joint>
  <link name="leg2_u1_link"/>
  <joint name="leg2_u1" type="revolute">
    <parent link="base"/>
    <child link="leg2_u1_link"/>
    <origin xyz="0.56381557247154501 0.20521208599540122 0" rpy="0.66124722488115806 -0 -0.7272003264174508"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg2_cylinder"/>
  <joint name="leg2_u2" type="revolute">
    <parent link="leg2_u1_link"/>
    <child link="leg2_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg2_rod"/>
  <joint name="leg2_act" type="prismatic">
    <parent link="leg2_cylinder"/>
    <child link="leg2_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg2_s1_link"/>
  <joint name="leg2_s1" type="revolute">
    <parent link="leg2_rod"/>
    <child link="leg2_s1_link"/>
    <origin xyz="0 0 1.013650164524184" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg2_s2_link"/>
  <joint name="leg2_s2" type="revolute">
    <parent link="leg2_s1_link"/>
    <child link="leg2_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg2_ball"/>
  <joint name="leg2_s3" type="revolute">
    <parent link="leg2_s2_link"/>
    <child link="leg2_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg2_tip"/>
  <joint name="leg2_fix" type="fixed">
    <parent link="leg2_ball"/>
    <child link="leg2_tip"/>
    <origin xyz="-0.2847708873211392 0.074478695854514304 -0.05795226999990389" rpy="-0.52653704766588683 0.42052852729479256 0.61228383521186946"/>
  </joint>
  <link name="leg3_u1_link"/>
  <joint name="leg3_u1" type="revolute">
    <parent link="base"/>
    <child link="leg3_u1_link"/>
    <origin xyz="0.20521208599540128 0.56381557247154501 0" rpy="0.3638458182840576 -0.06021768462467602 -0.022913023309506966"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg3_cylinder"/>
  <joint name="leg3_u2" type="revolute">
    <parent link="leg3_u1_link"/>
    <child link="leg3_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg3_rod"/>
  <joint name="leg3_act" type="prismatic">
    <parent link="leg3_cylinder"/>
    <child link="leg3_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg3_s1_link"/>
  <joint name="leg3_s1" type="revolute">
    <parent link="leg3_rod"/>
    <child link="leg3_s1_link"/>
    <origin xyz="0 0 0.8575950145118646" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg3_s2_link"/>
  <joint name="leg3_s2" type="revolute">
    <parent link="leg3_s1_link"/>
    <child link="leg3_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg3_ball"/>
  <joint name="leg3_s3" type="revolute">
    <parent link="leg3_s2_link"/>
    <child link="leg3_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg3_tip"/>
  <joint name="leg3_fix" type="fixed">
    <parent link="leg3_ball"/>
    <child link="leg3_tip"/>
    <origin xyz="-0.1437471488957604 -0.24286309681425097 0.10175595014608163" rpy="-0.36315569496667977 0.064424695694965395 0"/>
  </joint>
  <link name="leg4_u1_link"/>
  <joint name="leg4_u1" type="revolute">
    <parent link="base"/>
    <child link="leg4_u1_link"/>
    <origin xyz="-0.20521208599540122 0.56381557247154501 0" rpy="0.66124722488115817 0 0.84359600037744564"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg4_cylinder"/>
  <joint name="leg4_u2" type="revolute">
    <parent link="leg4_u1_link"/>
    <child link="leg4_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg4_rod"/>
  <joint name="leg4_act" type="prismatic">
    <parent link="leg4_cylinder"/>
    <child link="leg4_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg4_s1_link"/>
  <joint name="leg4_s1" type="revolute">
    <parent link="leg4_rod"/>
    <child link="leg4_s1_link"/>
    <origin xyz="0 0 1.013650164524184" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg4_s2_link"/>
  <joint name="leg4_s2" type="revolute">
    <parent link="leg4_s1_link"/>
    <child link="leg4_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg4_ball"/>
  <joint name="leg4_s3" type="revolute">
    <parent link="leg4_s2_link"/>
    <child link="leg4_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg4_tip"/>
  <joint name="leg4_fix" type="fixed">
    <parent link="leg4_ball"/>
    <child link="leg4_tip"/>
    <origin xyz="-0.28477088732113925 0.074478695854514346 -0.057952269999903938" rpy="-0.47736754024420974 -0.47659646733144811 -0.72552079582438012"/>
  </joint>
  <link name="leg5_u1_link"/>
  <joint name="leg5_u1" type="revolute">
    <parent link="base"/>
    <child link="leg5_u1_link"/>
    <origin xyz="-0.56381557247154501 0.20521208599540133 0" rpy="0.073674605906474441 0.36146796579375995 0.026096174741070302"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg5_cylinder"/>
  <joint name="leg5_u2" type="revolute">
    <parent link="leg5_u1_link"/>
    <child link="leg5_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg5_rod"/>
  <joint name="leg5_act" type="prismatic">
    <parent link="leg5_cylinder"/>
    <child link="leg5_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg5_s1_link"/>
  <joint name="leg5_s1" type="revolute">
    <parent link="leg5_rod"/>
    <child link="leg5_s1_link"/>
    <origin xyz="0 0 0.8575950145118646" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg5_s2_link"/>
  <joint name="leg5_s2" type="revolute">
    <parent link="leg5_s1_link"/>
    <child link="leg5_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg5_ball"/>
  <joint name="leg5_s3" type="revolute">
    <parent link="leg5_s2_link"/>
    <child link="leg5_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg5_tip"/>
  <joint name="leg5_fix" type="fixed">
    <parent link="leg5_ball"/>
    <child link="leg5_tip"/>
    <origin xyz="0.23927471238424475 -0.14964403971861054 0.10175595014608164" rpy="-0.068905844639120681 -0.36236746217196208 -3.710399534322114e-18"/>
  </joint>
  <link name="leg6_u1_link"/>
  <joint name="leg6_u1" type="revolute">
    <parent link="base"/>
    <child link="leg6_u1_link"/>
    <origin xyz="-0.56381557247154501 -0.20521208599540119 0" rpy="0.66124722488115817 -0 2.4143923271723424"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg6_cylinder"/>
  <joint name="leg6_u2" type="revolute">
    <parent link="leg6_u1_link"/>
    <child link="leg6_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg6_rod"/>
  <joint name="leg6_act" type="prismatic">
    <parent link="leg6_cylinder"/>
    <child link="leg6_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg6_s1_link"/>
  <joint name="leg6_s1" type="revolute">
    <parent link="leg6_rod"/>
    <child link="leg6_s1_link"/>
    <origin xyz="0 0 1.013650164524184" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg6_s2_link"/>
  <joint name="leg6_s2" type="revolute">
    <parent link="leg6_s1_link"/>
    <child link="leg6_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg6_ball"/>
  <joint name="leg6_s3" type="revolute">
    <parent link="leg6_s2_link"/>
    <child link="leg6_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg6_tip"/>
  <joint name="leg6_fix" type="fixed">
    <parent link="leg6_ball"/>
    <child link="leg6_tip"/>
    <origin xyz="-0.28477088732113925 0.07447869585451436 -0.057952269999903938" rpy="0.52653704766588683 -0.42052852729479262 -2.5293088183779235"/>
  </joint>
  <link name="leg7_u1_link"/>
  <joint name="leg7_u1" type="revolute">
    <parent link="base"/>
    <child link="leg7_u1_link"/>
    <origin xyz="-0.20521208599540111 -0.56381557247154501 0" rpy="-0.36384581828405776 0.060217684624675707 -0.022913023309506855"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg7_cylinder"/>
  <joint name="leg7_u2" type="revolute">
    <parent link="leg7_u1_link"/>
    <child link="leg7_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg7_rod"/>
  <joint name="leg7_act" type="prismatic">
    <parent link="leg7_cylinder"/>
    <child link="leg7_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg7_s1_link"/>
  <joint name="leg7_s1" type="revolute">
    <parent link="leg7_rod"/>
    <child link="leg7_s1_link"/>
    <origin xyz="0 0 0.8575950145118646" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg7_s2_link"/>
  <joint name="leg7_s2" type="revolute">
    <parent link="leg7_s1_link"/>
    <child link="leg7_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg7_ball"/>
  <joint name="leg7_s3" type="revolute">
    <parent link="leg7_s2_link"/>
    <child link="leg7_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg7_tip"/>
  <joint name="leg7_fix" type="fixed">
    <parent link="leg7_ball"/>
    <child link="leg7_tip"/>
    <origin xyz="0.14374714889576057 0.24286309681425092 0.10175595014608159" rpy="0.36315569496667988 -0.064424695694965048 0"/>
  </joint>
  <link name="leg8_u1_link"/>
  <joint name="leg8_u1" type="revolute">
    <parent link="base"/>
    <child link="leg8_u1_link"/>
    <origin xyz="0.20521208599540139 -0.56381557247154501 0" rpy="0.66124722488115817 -0 -2.2979966532123473"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg8_cylinder"/>
  <joint name="leg8_u2" type="revolute">
    <parent link="leg8_u1_link"/>
    <child link="leg8_cylinder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg8_rod"/>
  <joint name="leg8_act" type="prismatic">
    <parent link="leg8_cylinder"/>
    <child link="leg8_rod"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.29999999999999999" upper="0.29999999999999999" effort="0" velocity="1"/>
  </joint>
  <link name="leg8_s1_link"/>
  <joint name="leg8_s1" type="revolute">
    <parent link="leg8_rod"/>
    <child link="leg8_s1_link"/>
    <origin xyz="0 0 1.013650164524184" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg8_s2_link"/>
  <joint name="leg8_s2" type="revolute">
    <parent link="leg8_s1_link"/>
    <child link="leg8_s2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg8_ball"/>
  <joint name="leg8_s3" type="revolute">
    <parent link="leg8_s2_link"/>
    <child link="leg8_ball"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" effort="0" velocity="1"/>
  </joint>
  <link name="leg8_tip"/>
  <joint name="leg8_fix" type="fixed">
    <parent link="leg8_ball"/>
    <child link="leg8_tip"/>
    <origin xyz="-0.28477088732113925 0.074478695854514332 -0.057952269999903917" rpy="0.47736754024420969 0.47659646733144817 2.416071857765413"/>
  </joint>
  <stiffpin version="1">
    <joint name="leg1_u1" passive="true"/>
    <joint name="leg1_u2" passive="true"/>
    <joint name="leg1_act" stiffness="1000000"/>
    <joint name="leg1_s1" passive="true"/>
    <joint name="leg1_s2" passive="true"/>
    <joint name="leg1_s3" passive="true"/>
    <joint name="leg2_u1" passive="true"/>
    <joint name="leg2_u2" passive="true"/>
    <joint name="leg2_act" stiffness="1000000"/>
    <joint name="leg2_s1" passive="true"/>
    <joint name="leg2_s2" passive="true"/>
    <joint name="leg2_s3" passive="true"/>
    <joint name="leg3_u1" passive="true"/>
    <joint name="leg3_u2" passive="true"/>
    <joint name="leg3_act" stiffness="1000000"/>
    <joint name="leg3_s1" passive="true"/>
    <joint name="leg3_s2" passive="true"/>
    <joint name="leg3_s3" passive="true"/>
    <joint name="leg4_u1" passive="true"/>
    <joint name="leg4_u2" passive="true"/>
    <joint name="leg4_act" stiffness="1000000"/>
    <joint name="leg4_s1" passive="true"/>
    <joint name="leg4_s2" passive="true"/>
    <joint name="leg4_s3" passive="true"/>
    <joint name="leg5_u1" passive="true"/>
    <joint name="leg5_u2" passive="true"/>
    <joint name="leg5_act" stiffness="1000000"/>
    <joint name="leg5_s1" passive="true"/>
    <joint name="leg5_s2" passive="true"/>
    <joint name="leg5_s3" passive="true"/>
    <joint name="leg6_u1" passive="true"/>
    <joint name="leg6_u2" passive="true"/>
    <joint name="leg6_act" stiffness="1000000"/>
    <joint name="leg6_s1" passive="true"/>
    <joint name="leg6_s2" passive="true"/>
    <joint name="leg6_s3" passive="true"/>
    <joint name="leg7_u1" passive="true"/>
    <joint name="leg7_u2" passive="true"/>
    <joint name="leg7_act" stiffness="1000000"/>
    <joint name="leg7_s1" passive="true"/>
    <joint name="leg7_s2" passive="true"/>
    <joint name="leg7_s3" passive="true"/>
    <joint name="leg8_u1" passive="true"/>
    <joint name="leg8_u2" passive="true"/>
    <joint name="leg8_act" stiffness="1000000"/>
    <joint name="leg8_s1" passive="true"/>
    <joint name="leg8_s2" passive="true"/>
    <joint name="leg8_s3" passive="true"/>
    <platform name="platform">
      <leg tip="leg1_tip"/>
      <leg tip="leg2_tip"/>
      <leg tip="leg3_tip"/>
      <leg tip="leg4_tip"/>
      <leg tip="leg5_tip"/>
      <leg tip="leg6_tip"/>
      <leg tip="leg7_tip"/>
      <leg tip="leg8_tip"/>
    </platform>
  </stiffpin>
</robot>
