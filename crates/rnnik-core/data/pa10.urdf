<?xml version="1.0"?>
<!-- Mitsubishi PA-10-7C (rnnik): standard DH A_i = Rz(theta_i) Tz(d_i) Rx(alpha_i), all a_i = 0,
     no theta offsets. Each joint's origin is the previous DH row's Tz(d) Rx(alpha); every joint turns
     about its own z. Base frame on the mounting plate, z up; lengths in m, angles in rad, speeds in
     rad/s. Matches rnnik's Robot::pa10() (docs/method.md, section 1). -->
<robot name="pa10">
  <material name="white"><color rgba="0.92 0.92 0.92 1"/></material>
  <material name="blue"><color rgba="0.2 0.35 0.7 1"/></material>
  <material name="grey"><color rgba="0.4 0.4 0.4 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.02"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="link1">
    <visual>
      <origin xyz="0 0 0.1585" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.277"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <link name="link2">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="link3">
    <visual>
      <origin xyz="0 0 0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.31"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <link name="link4">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="link5">
    <visual>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.36"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <link name="link6">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.10"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="link7">
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="flange"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0892327760299634" upper="3.0892327760299634" effort="100" velocity="1"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.317" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5882496193148399" upper="1.5882496193148399" effort="100" velocity="1"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.036872898470133" upper="3.036872898470133" effort="100" velocity="2"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.45" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3911010752322315" upper="2.3911010752322315" effort="100" velocity="2"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.4505895925855405" upper="4.4505895925855405" effort="100" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.48" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8797932657906435" upper="2.8797932657906435" effort="100" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="100" velocity="6.283185307179586"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
  </joint>
</robot>
