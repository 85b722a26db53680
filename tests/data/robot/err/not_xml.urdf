<robot name="bad">
  <link name="base">
  <joint name="j1" type="revolute">
</robot>
