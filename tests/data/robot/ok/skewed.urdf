<?xml version="1.0"?>
<!-- Joints with rotated axes and origin offsets, a prismatic lift and a continuous last joint. -->
<robot name="skewed">
  <link name="base"><collision><geometry><box size="0.3 0.3 0.1"/></geometry></collision></link>
  <link name="lift"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <link name="l1"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <link name="l4"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <link name="l5"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <link name="l6"><collision><origin xyz="0 0 0.08"/><geometry><capsule radius="0.04" length="0.12"/></geometry></collision></link>
  <joint name="lift_joint" type="prismatic">
    <parent link="base"/>
    <child link="lift"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.4" effort="50" velocity="0.2"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="lift"/>
    <child link="l1"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="50" velocity="1.5"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0.02 0.15" rpy="0.2 0 0"/>
    <axis xyz="0 0.7071068 0.7071068"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="1.5"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0 0 0.25" rpy="0 0.1 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="1.5"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0.01 0 0.25" rpy="0 0 0.5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="2.2" effort="50" velocity="1.5"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0 0 0.2" rpy="-0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="50" velocity="1.5"/>
  </joint>
  <joint name="j6" type="continuous">
    <parent link="l5"/>
    <child link="l6"/>
    <origin xyz="0 0 0.12" rpy="0 0.4 0"/>
    <axis xyz="0.6 0.8 0"/>
    <limit effort="50" velocity="1.5"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed"><parent link="l6"/><child link="tool"/><origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/></joint>
</robot>
