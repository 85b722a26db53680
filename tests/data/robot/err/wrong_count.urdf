<robot name="count">
  <link name="base"/>
  <joint name="j" type="fixed"><parent link="base"/><child link="l"/><origin xyz="0 0"/></joint>
  <link name="l"/>
</robot>
