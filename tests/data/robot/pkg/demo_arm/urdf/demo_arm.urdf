<?xml version="1.0"?>
<robot name="demo_arm">
  <link name="base"><collision><geometry><mesh filename="package://demo_arm/meshes/base.stl"/></geometry></collision></link>
  <link name="upper"><collision><geometry><mesh filename="package://demo_arm/meshes/link.stl" scale="1 1 0.8"/></geometry></collision></link>
  <link name="fore"><collision><geometry><mesh filename="package://demo_arm/meshes/link.stl" scale="1 1 0.8"/></geometry></collision></link>
  <link name="wrist"><collision><geometry><mesh filename="package://demo_arm/meshes/link.stl" scale="1 1 0.8"/></geometry></collision></link>
  <link name="hand"><collision><geometry><mesh filename="package://demo_arm/meshes/link.stl" scale="1 1 0.8"/></geometry></collision></link>
  <joint name="turn" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="50" velocity="1.5"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="1.5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="fore"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="1.5"/>
  </joint>
  <joint name="roll" type="revolute">
    <parent link="wrist"/>
    <child link="hand"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="50" velocity="1.5"/>
  </joint>
  <link name="tool"><collision><geometry><mesh filename="package://shared_meshes/tool.stl"/></geometry></collision></link>
  <joint name="pitch" type="revolute">
    <parent link="hand"/>
    <child link="tool"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="1.5"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed"><parent link="tool"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>
</robot>
