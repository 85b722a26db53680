<?xml version="1.0"?>
<!-- A six-joint arm laid out like a UR5: joint origins carry rpy rotations and the joint
     axes are mostly y. Written for skillasm's tests. -->
<robot name="six_axis">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <link name="world_mount"/>
  <joint name="mount_joint" type="fixed">
    <parent link="world_mount"/><child link="base_link"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <inertial><mass value="4.0"/><inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/></inertial>
    <visual><geometry><mesh filename="package://six_axis/meshes/base.dae"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.075" length="0.08"/></geometry></collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="150" velocity="3.15"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="shoulder_link">
    <collision><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.570796 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185" upper="6.283185" effort="150" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <collision><origin xyz="0 0 0.2125"/><geometry><cylinder radius="0.055" length="0.425"/></geometry></collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141593" upper="3.141593" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <collision><origin xyz="0 0 0.196"/><geometry><cylinder radius="0.045" length="0.392"/></geometry></collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.570796 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185" upper="6.283185" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_1_link"><collision><geometry><sphere radius="0.045"/></geometry></collision></link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_2_link"><collision><geometry><sphere radius="0.045"/></geometry></collision></link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185" upper="6.283185" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_3_link"><collision><geometry><cylinder radius="0.04" length="0.02"/></geometry></collision></link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.570796"/>
  </joint>
  <link name="ee_link"/>
  <transmission name="shoulder_pan_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_pan_joint"><hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_pan_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="base_link"><material>Gazebo/Grey</material></gazebo>
</robot>
