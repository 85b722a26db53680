<?xml version="1.0"?>
<!-- skillasm_mm: the built-in mobile manipulator of skillasm. An omnidirectional base (moved
     through the virtual joints x, y, theta, not part of this file) with two laser scanners at
     its corners, a mast with a head depth camera, and a 7-DOF arm with the KUKA LBR 4 geometry
     and joint limits on a pedestal.
     Frames: base_link at the floor under the base centre, x forward, z up. Camera links are
     optical frames: z forward, x right, y down. Scanners scan in their link's x-y plane. -->
<robot name="skillasm_mm">
  <link name="base_link">
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.6 0.5 0.3"/></geometry></collision>
  </link>
  <link name="mast_link">
    <collision><origin xyz="0 0 0.55"/><geometry><box size="0.1 0.1 1.1"/></geometry></collision>
  </link>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mast_link"/>
    <origin xyz="-0.2 0 0.3" rpy="0 0 0"/>
  </joint>
  <link name="head_link">
    <collision><origin xyz="0 0 0"/><geometry><box size="0.08 0.2 0.08"/></geometry></collision>
  </link>
  <joint name="head_joint" type="fixed">
    <parent link="mast_link"/>
    <child link="head_link"/>
    <origin xyz="0 0 1.15" rpy="0 0 0"/>
  </joint>
  <link name="head_camera_link"/>
  <joint name="head_camera_tilt_joint" type="fixed">
    <parent link="head_link"/>
    <child link="head_camera_link"/>
    <origin xyz="0.05 0 0" rpy="0 0.6 0"/>
  </joint>
  <link name="head_camera"/>
  <joint name="head_camera_optical_joint" type="fixed">
    <parent link="head_camera_link"/>
    <child link="head_camera"/>
    <origin xyz="0 0 0" rpy="-1.570796 0 -1.570796"/>
  </joint>
  <link name="pedestal_link">
    <collision><origin xyz="0 0 0.125"/><geometry><box size="0.15 0.15 0.25"/></geometry></collision>
  </link>
  <joint name="pedestal_joint" type="fixed">
    <parent link="base_link"/>
    <child link="pedestal_link"/>
    <origin xyz="0.2 0 0.3" rpy="0 0 0"/>
  </joint>
  <link name="arm_base_link"/>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="pedestal_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>
  <link name="link1">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.2"/></geometry></collision>
  </link>
  <joint name="a1" type="revolute">
    <parent link="arm_base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="1.9199"/>
  </joint>
  <link name="link2">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.065" length="0.2"/></geometry></collision>
  </link>
  <joint name="a2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="100" velocity="1.9199"/>
  </joint>
  <link name="link3">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.065" length="0.2"/></geometry></collision>
  </link>
  <joint name="a3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="2.2340"/>
  </joint>
  <link name="link4">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></collision>
  </link>
  <joint name="a4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="100" velocity="2.2340"/>
  </joint>
  <link name="link5">
    <collision><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.12"/></geometry></collision>
  </link>
  <joint name="a5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="3.5605"/>
  </joint>
  <link name="link6">
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="a6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="100" velocity="3.2114"/>
  </joint>
  <link name="link7">
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.03"/></geometry></collision>
  </link>
  <joint name="a7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="3.2114"/>
  </joint>
  <link name="gripper_palm">
    <collision><origin xyz="0 0 0.03"/><geometry><box size="0.08 0.13 0.06"/></geometry></collision>
  </link>
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="link7"/>
    <child link="gripper_palm"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
  </joint>
  <link name="finger_left">
    <collision><origin xyz="0 0.0075 0.039"/><geometry><box size="0.02 0.015 0.078"/></geometry></collision>
  </link>
  <joint name="finger_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="finger_left"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0000" upper="0.0500" effort="100" velocity="0.1000"/>
  </joint>
  <link name="finger_right">
    <collision><origin xyz="0 -0.0075 0.039"/><geometry><box size="0.02 0.015 0.078"/></geometry></collision>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="finger_right"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0000" upper="0.0500" effort="100" velocity="0.1000"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_joint" type="fixed">
    <parent link="gripper_palm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
  </joint>
  <link name="hand_camera">
    <collision><origin xyz="0 0 0"/><geometry><box size="0.03 0.06 0.03"/></geometry></collision>
  </link>
  <joint name="hand_camera_joint" type="fixed">
    <parent link="gripper_palm"/>
    <child link="hand_camera"/>
    <origin xyz="0.06 0 0.03" rpy="0 -0.26 0"/>
  </joint>
  <!-- Two planar laser scanners at opposite corners of the base, like the SICK S300s of a KUKA
       omniRob: 20 cm above the floor, each turned away from the base by 45 degrees, so that
       their 270 degree fans together see all around it. No collision geometry: they stand
       in the corners of the base's box. Listed last so that the other links keep their order. -->
  <link name="lidar_front_left_link"/>
  <joint name="lidar_front_left_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_front_left_link"/>
    <origin xyz="0.3 0.25 0.2" rpy="0 0 0.785398163"/>
  </joint>
  <link name="lidar_rear_right_link"/>
  <joint name="lidar_rear_right_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_rear_right_link"/>
    <origin xyz="-0.3 -0.25 0.2" rpy="0 0 -2.356194490"/>
  </joint>
</robot>
