<?xml version="1.0"?>
<!-- The PA-10-7C of pa10.urdf with a tree around it, to test that loading picks the right chain:
     a camera on a pan joint off link3, and a gripper (palm, two prismatic fingers, one a mimic
     joint) after the flange. Lengths in m, angles in rad, speeds in rad/s or m/s. -->
<robot name="pa10_gripper">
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
  <!-- A branch off the chain: a camera on the upper arm, with its own pan joint. -->
  <joint name="camera_mount_joint" type="fixed">
    <parent link="link3"/>
    <child link="camera_mount"/>
    <origin xyz="0.06 0 0.2" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="camera_pan" type="revolute">
    <parent link="camera_mount"/>
    <child link="camera_link"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="3"/>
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

  <!-- A parallel gripper after the flange: a palm and two fingers on prismatic joints, the right
       finger mimicking the left. -->
  <link name="palm">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.04 0.12 0.04"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="finger_left">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.01 0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="finger_right">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.01 0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="camera_mount"/>
  <link name="camera_link">
    <visual>
      <geometry><box size="0.03 0.08 0.03"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="flange"/>
    <child link="palm"/>
    <origin xyz="0 0 0.02" rpy="0 0 0.7853981633974483"/>
  </joint>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_left"/>
    <origin xyz="0 0.01 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_right"/>
    <origin xyz="0 -0.01 0.04" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
</robot>
