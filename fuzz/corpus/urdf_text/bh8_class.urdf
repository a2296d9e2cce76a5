<?xml version="1.0"?>
<!-- A BH8-class hand (Barrett BH8-282 kinematics), written for forceflow (MIT) from published
     dimensions. 3 fingers, 8 joints, 4 actuators: the spread (j11, with j21 mimicking it across
     fingers 1 and 2) and one flexion per finger (the distal joint mimics the proximal one at
     0.84 / 2.44). Link lengths: knuckle 0.05 m, proximal 0.070 m, distal 0.055 m to the tip
     (GraspIt! DH lengths). The original collision geometry is meshes; this file uses boxes of
     0.02 m section (our choice) and capsule-free primitives. The fingers point along +z of the
     palm at zero angles; the palm plane is the palm frame (+z toward the fingers). -->
<robot name="bh8_class">
  <link name="bh_base">
    <collision><origin xyz="0 0 0.0126"/><geometry><cylinder radius="0.045" length="0.0252"/></geometry></collision>
  </link>
  <link name="palm"/>
  <joint name="palm_face" type="fixed">
    <parent link="bh_base"/><child link="palm"/>
    <origin xyz="0 0 0.0252"/>
  </joint>
  <link name="finger_1_knuckle">
    <collision><origin xyz="-0.025 0.0 0.017"/><geometry><box size="0.05 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j11" type="revolute">
    <parent link="bh_base"/><child link="finger_1_knuckle"/>
    <origin xyz="-0.025 0.0 0.0252" rpy="0.0 0.0 1.5708"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="3.1416" effort="1" velocity="1"/>
  </joint>
  <link name="finger_1_proximal">
    <collision><origin xyz="-0.035 0.0 0.0"/><geometry><box size="0.07 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j12" type="revolute">
    <parent link="finger_1_knuckle"/><child link="finger_1_proximal"/>
    <origin xyz="-0.05 0.0 0.0339" rpy="1.5708 0.0 0.0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="2.44" effort="1" velocity="1"/>
  </joint>
  <link name="finger_1_distal">
    <collision><origin xyz="-0.0275 0.0 0.0"/><geometry><box size="0.055 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j13" type="revolute">
    <parent link="finger_1_proximal"/><child link="finger_1_distal"/>
    <origin xyz="-0.069936 0.003 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.84" effort="1" velocity="1"/>
    <mimic joint="j12" multiplier="0.3442622950819672" offset="0"/>
  </joint>
  <link name="finger_1_tip"/>
  <joint name="finger_1_tip" type="fixed">
    <parent link="finger_1_distal"/><child link="finger_1_tip"/>
    <origin xyz="-0.055 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="finger_2_knuckle">
    <collision><origin xyz="-0.025 0.0 0.017"/><geometry><box size="0.05 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j21" type="revolute">
    <parent link="bh_base"/><child link="finger_2_knuckle"/>
    <origin xyz="0.025 0.0 0.0252" rpy="0.0 0.0 1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="3.1416" effort="1" velocity="1"/>
    <mimic joint="j11" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_2_proximal">
    <collision><origin xyz="-0.035 0.0 0.0"/><geometry><box size="0.07 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j22" type="revolute">
    <parent link="finger_2_knuckle"/><child link="finger_2_proximal"/>
    <origin xyz="-0.05 0.0 0.0339" rpy="1.5708 0.0 0.0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="2.44" effort="1" velocity="1"/>
  </joint>
  <link name="finger_2_distal">
    <collision><origin xyz="-0.0275 0.0 0.0"/><geometry><box size="0.055 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j23" type="revolute">
    <parent link="finger_2_proximal"/><child link="finger_2_distal"/>
    <origin xyz="-0.069936 0.003 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.84" effort="1" velocity="1"/>
    <mimic joint="j22" multiplier="0.3442622950819672" offset="0"/>
  </joint>
  <link name="finger_2_tip"/>
  <joint name="finger_2_tip" type="fixed">
    <parent link="finger_2_distal"/><child link="finger_2_tip"/>
    <origin xyz="-0.055 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="finger_3_knuckle">
    <collision><origin xyz="-0.025 0.0 0.017"/><geometry><box size="0.05 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j31" type="fixed">
    <parent link="bh_base"/><child link="finger_3_knuckle"/>
    <origin xyz="0.0 0.0 0.0252" rpy="0.0 0.0 -1.570796327"/>
  </joint>
  <link name="finger_3_proximal">
    <collision><origin xyz="-0.035 0.0 0.0"/><geometry><box size="0.07 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j32" type="revolute">
    <parent link="finger_3_knuckle"/><child link="finger_3_proximal"/>
    <origin xyz="-0.05 0.0 0.0339" rpy="1.5708 0.0 0.0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="2.44" effort="1" velocity="1"/>
  </joint>
  <link name="finger_3_distal">
    <collision><origin xyz="-0.0275 0.0 0.0"/><geometry><box size="0.055 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="j33" type="revolute">
    <parent link="finger_3_proximal"/><child link="finger_3_distal"/>
    <origin xyz="-0.069936 0.003 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.84" effort="1" velocity="1"/>
    <mimic joint="j32" multiplier="0.3442622950819672" offset="0"/>
  </joint>
  <link name="finger_3_tip"/>
  <joint name="finger_3_tip" type="fixed">
    <parent link="finger_3_distal"/><child link="finger_3_tip"/>
    <origin xyz="-0.055 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
