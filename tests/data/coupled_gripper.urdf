<?xml version="1.0"?>
<!-- A forceflow test file (MIT): a coupled two-finger gripper in the manner of linkage hands
     (Robotiq-style): one actuator drives both fingers' proximal joints, the second finger's in
     mirror (multiplier 1 about a mirrored axis), and each distal joint follows its proximal
     one at 0.5 with an offset; box links of 0.016 m section, a sensor frame on each distal
     link, the palm facing +z. -->
<robot name="coupled_gripper">
  <link name="palm">
    <collision><origin xyz="0 0 -0.01"/><geometry><box size="0.1 0.04 0.02"/></geometry></collision>
  </link>
  <link name="left_proximal">
    <collision><origin xyz="0 0 0.025"/><geometry><box size="0.016 0.016 0.05"/></geometry></collision>
  </link>
  <joint name="left_proximal_joint" type="revolute">
    <parent link="palm"/><child link="left_proximal"/>
    <origin xyz="-0.04 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="5" velocity="1"/>
  </joint>
  <link name="left_distal">
    <collision><origin xyz="0 0 0.02"/><geometry><box size="0.016 0.016 0.04"/></geometry></collision>
  </link>
  <joint name="left_distal_joint" type="revolute">
    <parent link="left_proximal"/><child link="left_distal"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="1.2" effort="5" velocity="1"/>
    <mimic joint="left_proximal_joint" multiplier="0.5" offset="-0.1"/>
  </joint>
  <link name="left_pad"/>
  <joint name="left_pad_mount" type="fixed">
    <parent link="left_distal"/><child link="left_pad"/>
    <origin xyz="0.008 0 0.02"/>
  </joint>
  <link name="left_tip"/>
  <joint name="left_tip_joint" type="fixed">
    <parent link="left_distal"/><child link="left_tip"/>
    <origin xyz="0 0 0.04"/>
  </joint>
  <link name="right_proximal">
    <collision><origin xyz="0 0 0.025"/><geometry><box size="0.016 0.016 0.05"/></geometry></collision>
  </link>
  <joint name="right_proximal_joint" type="revolute">
    <parent link="palm"/><child link="right_proximal"/>
    <origin xyz="0.04 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.2" upper="1.6" effort="5" velocity="1"/>
    <mimic joint="left_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="right_distal">
    <collision><origin xyz="0 0 0.02"/><geometry><box size="0.016 0.016 0.04"/></geometry></collision>
  </link>
  <joint name="right_distal_joint" type="revolute">
    <parent link="right_proximal"/><child link="right_distal"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="1.2" effort="5" velocity="1"/>
    <mimic joint="right_proximal_joint" multiplier="0.5" offset="-0.1"/>
  </joint>
  <link name="right_pad"/>
  <joint name="right_pad_mount" type="fixed">
    <parent link="right_distal"/><child link="right_pad"/>
    <origin xyz="-0.008 0 0.02"/>
  </joint>
  <link name="right_tip"/>
  <joint name="right_tip_joint" type="fixed">
    <parent link="right_distal"/><child link="right_tip"/>
    <origin xyz="0 0 0.04"/>
  </joint>
</robot>
