<?xml version="1.0"?>
<!-- A forceflow test file (MIT): the paper hand written as plain URDF, its palm facing the
     palm frame's -z (load it with palm_normal = -z). -->
<robot name="paper_hand">
  <!-- The palm is the root link: the fingers close toward its -z. -->
  <link name="world"/>
  <link name="f0_proximal">
    <collision>
      <origin xyz="0 0 -0.2"/>
      <geometry><capsule radius="0.025" length="0.4"/></geometry>
    </collision>
  </link>
  <joint name="f0_j0" type="revolute">
    <parent link="world"/><child link="f0_proximal"/>
    <origin xyz="0.2 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7853981633974483" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <link name="f0_distal">
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry><capsule radius="0.025" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="f0_j1" type="revolute">
    <parent link="f0_proximal"/><child link="f0_distal"/>
    <origin xyz="0 0 -0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7853981633974483" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <link name="f0_tip"/>
  <joint name="f0_tip" type="fixed">
    <parent link="f0_distal"/><child link="f0_tip"/>
    <origin xyz="0 0 -0.3"/>
  </joint>
  <link name="f1_proximal">
    <collision>
      <origin xyz="0 0 -0.2"/>
      <geometry><capsule radius="0.025" length="0.4"/></geometry>
    </collision>
  </link>
  <joint name="f1_j0" type="revolute">
    <parent link="world"/><child link="f1_proximal"/>
    <origin xyz="-0.2 0.12 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <link name="f1_distal">
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry><capsule radius="0.025" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="f1_j1" type="revolute">
    <parent link="f1_proximal"/><child link="f1_distal"/>
    <origin xyz="0 0 -0.4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <link name="f1_tip"/>
  <joint name="f1_tip" type="fixed">
    <parent link="f1_distal"/><child link="f1_tip"/>
    <origin xyz="0 0 -0.3"/>
  </joint>
  <link name="f2_proximal">
    <collision>
      <origin xyz="0 0 -0.2"/>
      <geometry><capsule radius="0.025" length="0.4"/></geometry>
    </collision>
  </link>
  <joint name="f2_j0" type="revolute">
    <parent link="world"/><child link="f2_proximal"/>
    <origin xyz="-0.2 -0.12 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <link name="f2_distal">
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry><capsule radius="0.025" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="f2_j1" type="revolute">
    <parent link="f2_proximal"/><child link="f2_distal"/>
    <origin xyz="0 0 -0.4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <link name="f2_tip"/>
  <joint name="f2_tip" type="fixed">
    <parent link="f2_distal"/><child link="f2_tip"/>
    <origin xyz="0 0 -0.3"/>
  </joint>
</robot>
