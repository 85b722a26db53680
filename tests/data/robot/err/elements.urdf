<?xml version="1.0"?>
<robot name="elements">
  <link name="base"/>
  <link name="base"/>
  <link name="l1"><collision><geometry><mesh filename="m.stl" scale="1 0 1"/></geometry></collision></link>
  <link name="l2"><collision><geometry><mesh filename="package://nofile"/></geometry></collision></link>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="l6"/>
  <link name="l7"/>
  <link name="l8"/>
  <joint name="j1" type="floating">
    <parent link="base"/>
    <child link="l1"/>
  </joint>
  <joint name="j1" type="fixed">
    <parent link="base"/>
    <child link="l1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="1e9 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="-2"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/>
    <child link="l4"/>
    <axis xyz="0 0 1"/>
    <limit lower="NaN" upper="1" effort="1" velocity="0"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l4"/>
    <child link="l5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j5"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="l5"/>
    <child link="l6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j5"/>
  </joint>
  <joint name="j7" type="revolute">
    <parent link="l6"/>
    <child link="l7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j8"/>
  </joint>
  <joint name="j8" type="fixed">
    <parent link="l7"/>
    <child link="l8"/>
  </joint>
</robot>
