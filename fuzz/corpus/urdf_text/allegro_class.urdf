<?xml version="1.0"?>
<!-- An Allegro-class hand (4 fingers, 16 revolute joints), written for forceflow (MIT) from the
     published dimensions of the Allegro Hand v3 (right). Box links 0.0196 x 0.0275 m in
     section, sphere fingertips of radius 0.012 m. The fingers point along +z of base_link at
     zero angles and flex toward +x; the palm plane is the front face of the palm box (frame
     "palm", its +z along base_link +x). The file gives no torque limits. -->
<robot name="allegro_class">
  <link name="base_link">
    <collision><origin xyz="-0.0093 0 -0.0475"/><geometry><box size="0.0408 0.113 0.095"/></geometry></collision>
  </link>
  <link name="palm"/>
  <joint name="palm_face" type="fixed">
    <parent link="base_link"/><child link="palm"/>
    <origin xyz="0.0111 0 -0.0475" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="index_0">
    <collision><origin xyz="0 0 0.0082"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></collision>
  </link>
  <joint name="joint_0" type="revolute">
    <parent link="base_link"/><child link="index_0"/>
    <origin xyz="0.0 0.0435 -0.001542" rpy="-0.08726646255 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="0" velocity="1"/>
  </joint>
  <link name="index_1">
    <collision><origin xyz="0 0 0.027"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></collision>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="index_0"/><child link="index_1"/>
    <origin xyz="0.0 0.0 0.0164" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="0" velocity="1"/>
  </joint>
  <link name="index_2">
    <collision><origin xyz="0 0 0.0192"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></collision>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="index_1"/><child link="index_2"/>
    <origin xyz="0.0 0.0 0.054" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="0" velocity="1"/>
  </joint>
  <link name="index_3">
    <collision><origin xyz="0 0 0.01335"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></collision>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="index_2"/><child link="index_3"/>
    <origin xyz="0.0 0.0 0.0384" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="0" velocity="1"/>
  </joint>
  <link name="index_tip">
    <collision><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="index_tip" type="fixed">
    <parent link="index_3"/><child link="index_tip"/>
    <origin xyz="0 0 0.0267"/>
  </joint>
  <link name="middle_0">
    <collision><origin xyz="0 0 0.0082"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></collision>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="base_link"/><child link="middle_0"/>
    <origin xyz="0.0 0.0 0.0007" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="0" velocity="1"/>
  </joint>
  <link name="middle_1">
    <collision><origin xyz="0 0 0.027"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></collision>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="middle_0"/><child link="middle_1"/>
    <origin xyz="0.0 0.0 0.0164" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="0" velocity="1"/>
  </joint>
  <link name="middle_2">
    <collision><origin xyz="0 0 0.0192"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></collision>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="middle_1"/><child link="middle_2"/>
    <origin xyz="0.0 0.0 0.054" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="0" velocity="1"/>
  </joint>
  <link name="middle_3">
    <collision><origin xyz="0 0 0.01335"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></collision>
  </link>
  <joint name="joint_7" type="revolute">
    <parent link="middle_2"/><child link="middle_3"/>
    <origin xyz="0.0 0.0 0.0384" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="0" velocity="1"/>
  </joint>
  <link name="middle_tip">
    <collision><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="middle_tip" type="fixed">
    <parent link="middle_3"/><child link="middle_tip"/>
    <origin xyz="0 0 0.0267"/>
  </joint>
  <link name="ring_0">
    <collision><origin xyz="0 0 0.0082"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></collision>
  </link>
  <joint name="joint_8" type="revolute">
    <parent link="base_link"/><child link="ring_0"/>
    <origin xyz="0.0 -0.0435 -0.001542" rpy="0.08726646255 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="0" velocity="1"/>
  </joint>
  <link name="ring_1">
    <collision><origin xyz="0 0 0.027"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></collision>
  </link>
  <joint name="joint_9" type="revolute">
    <parent link="ring_0"/><child link="ring_1"/>
    <origin xyz="0.0 0.0 0.0164" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="0" velocity="1"/>
  </joint>
  <link name="ring_2">
    <collision><origin xyz="0 0 0.0192"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></collision>
  </link>
  <joint name="joint_10" type="revolute">
    <parent link="ring_1"/><child link="ring_2"/>
    <origin xyz="0.0 0.0 0.054" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="0" velocity="1"/>
  </joint>
  <link name="ring_3">
    <collision><origin xyz="0 0 0.01335"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></collision>
  </link>
  <joint name="joint_11" type="revolute">
    <parent link="ring_2"/><child link="ring_3"/>
    <origin xyz="0.0 0.0 0.0384" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="0" velocity="1"/>
  </joint>
  <link name="ring_tip">
    <collision><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="ring_tip" type="fixed">
    <parent link="ring_3"/><child link="ring_tip"/>
    <origin xyz="0 0 0.0267"/>
  </joint>
  <link name="thumb_0">
    <collision><origin xyz="-0.0179 0.009 0.0145"/><geometry><box size="0.0358 0.034 0.0455"/></geometry></collision>
  </link>
  <joint name="joint_12" type="revolute">
    <parent link="base_link"/><child link="thumb_0"/>
    <origin xyz="-0.0182 0.019333 -0.045987" rpy="0.0 -1.65806278845 -1.5707963259"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.263" upper="1.396" effort="0" velocity="1"/>
  </joint>
  <link name="thumb_1">
    <collision><origin xyz="0 0 0.00885"/><geometry><box size="0.0196 0.0275 0.0177"/></geometry></collision>
  </link>
  <joint name="joint_13" type="revolute">
    <parent link="thumb_0"/><child link="thumb_1"/>
    <origin xyz="-0.027 0.005 0.0399" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.105" upper="1.163" effort="0" velocity="1"/>
  </joint>
  <link name="thumb_2">
    <collision><origin xyz="0 0 0.0257"/><geometry><box size="0.0196 0.0275 0.0514"/></geometry></collision>
  </link>
  <joint name="joint_14" type="revolute">
    <parent link="thumb_1"/><child link="thumb_2"/>
    <origin xyz="0.0 0.0 0.0177" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.189" upper="1.644" effort="0" velocity="1"/>
  </joint>
  <link name="thumb_3">
    <collision><origin xyz="0 0 0.02115"/><geometry><box size="0.0196 0.0275 0.0423"/></geometry></collision>
  </link>
  <joint name="joint_15" type="revolute">
    <parent link="thumb_2"/><child link="thumb_3"/>
    <origin xyz="0.0 0.0 0.0514" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.162" upper="1.719" effort="0" velocity="1"/>
  </joint>
  <link name="thumb_tip">
    <collision><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="thumb_tip" type="fixed">
    <parent link="thumb_3"/><child link="thumb_tip"/>
    <origin xyz="0 0 0.0423"/>
  </joint>
</robot>
