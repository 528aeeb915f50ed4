<?xml version="1.0"?>
<!-- A differential-drive robot written for wmr-sense's import-robot tests: two wheels of radius
     0.05 m, 0.34 m apart, a caster, a lidar (base_scan), a camera (with an optical frame) and an IMU. -->
<robot name="diffbot">
  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <visual><origin xyz="-0.05 0 0.05"/><geometry><box size="0.4 0.3 0.15"/></geometry></visual>
    <collision><origin xyz="-0.05 0 0.05"/><geometry><box size="0.4 0.3 0.15"/></geometry></collision>
    <inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_left_link"/>
    <origin xyz="0 0.17 -0.03" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit effort="2" velocity="22"/>
  </joint>
  <link name="wheel_left_link">
    <collision><geometry><cylinder radius="0.05" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.17 -0.03" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit effort="2" velocity="20"/>
  </joint>
  <link name="wheel_right_link">
    <collision><geometry><cylinder radius="0.05" length="0.04"/></geometry></collision>
  </link>
  <joint name="caster_joint" type="continuous">
    <parent link="base_link"/><child link="caster_link"/>
    <origin xyz="-0.2 0 -0.055"/><axis xyz="0 1 0"/>
  </joint>
  <link name="caster_link"><collision><geometry><sphere radius="0.025"/></geometry></collision></link>
  <joint name="scan_joint" type="fixed">
    <parent link="base_link"/><child link="base_scan"/>
    <origin xyz="-0.03 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="base_scan"><visual><geometry><cylinder radius="0.03" length="0.04"/></geometry></visual></link>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/><child link="camera_link"/>
    <origin xyz="0.18 0 0.08" rpy="0 0.1 0"/>
  </joint>
  <link name="camera_link"/>
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="camera_optical_frame"/>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/><child link="imu_link"/>
    <origin xyz="0 0 0.02"/>
  </joint>
  <link name="imu_link"/>
</robot>
