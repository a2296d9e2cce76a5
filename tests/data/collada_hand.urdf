<?xml version="1.0"?>
<!-- A forceflow test file (MIT): one finger of one link whose collision is the mesh
     meshes/box_mm_y_up.dae; the palm faces +z. -->
<robot name="mesh_finger">
  <link name="palm"/>
  <link name="link">
    <collision><geometry><mesh filename="package://test_hands/meshes/box_mm_y_up.dae"/></geometry></collision>
  </link>
  <joint name="j0" type="revolute">
    <parent link="palm"/><child link="link"/>
    <origin xyz="0 0 0.01"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="tip"/>
  <joint name="tip" type="fixed">
    <parent link="link"/><child link="tip"/>
    <origin xyz="0 0 0.04"/>
  </joint>
</robot>
