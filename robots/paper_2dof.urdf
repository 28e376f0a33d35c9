<?xml version="1.0"?>
<!--
  The 2-DoF flexible-joint arm of Liu, Li, Wang (2018), section 6, Table 1.

  Links (Table 1): length l = 0.5, 0.5 m; joint to centre of mass d = 0.25, 0.25 m;
  mass m = 10, 4 kg; I_o = 1.0, 0.4 kg m^2.

  Choices the paper leaves open, made here:
  - I_o is taken about the centre of mass (izz below). The paper's figures cannot tell the two
    readings apart on their own; about the centre of mass is the usual convention of Table 1 style
    link tables. The other two principal moments (ixx = 0.01, iyy = I_o) only make the inertia
    physically valid (a slender link along x); they do not enter the planar dynamics.
  - Zero posture: at q = 0 both links lie along the base x axis; both joints turn about z.
  - Plane of motion: x-y. Whether gravity acts in that plane is the robot's setting, not the
    URDF's: paper_2dof.elastic.yaml sets gravity along -z (horizontal plane, no gravity torque),
    and gravity [0, -9.81, 0] gives the vertical plane.
-->
<robot name="paper_2dof">
  <link name="base_link"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="500" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="1.0"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="500" velocity="10"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.4"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
