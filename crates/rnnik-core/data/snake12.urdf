<?xml version="1.0"?>
<!-- A 12-joint revolute snake (rnnik scaling benchmarks): joint axes alternate y, z, y, z, ...;
     0.1 m between consecutive joints and from joint12 to the tip; limits +-150 deg, 2 rad/s.
     Straight up the base z axis at zero, tip at (0, 0, 1.3) m. -->
<robot name="snake12">
  <material name="green"><color rgba="0.3 0.7 0.3 1"/></material>
  <link name="base_link"/>
  <link name="segment1">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment2">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment3">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment4">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment5">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment6">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment7">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment8">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment9">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment10">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment11">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="segment12">
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="tip"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="segment1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="segment1"/>
    <child link="segment2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="segment2"/>
    <child link="segment3"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="segment3"/>
    <child link="segment4"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="segment4"/>
    <child link="segment5"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="segment5"/>
    <child link="segment6"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint7" type="revolute">
    <parent link="segment6"/>
    <child link="segment7"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint8" type="revolute">
    <parent link="segment7"/>
    <child link="segment8"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint9" type="revolute">
    <parent link="segment8"/>
    <child link="segment9"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint10" type="revolute">
    <parent link="segment9"/>
    <child link="segment10"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint11" type="revolute">
    <parent link="segment10"/>
    <child link="segment11"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="joint12" type="revolute">
    <parent link="segment11"/>
    <child link="segment12"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="10" velocity="2"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="segment12"/>
    <child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
</robot>
