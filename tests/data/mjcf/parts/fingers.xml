<mujocoinclude>
  <body name="f0_proximal" pos="0.2 0 0">
    <joint name="f0_j0" axis="0 1 0"/>
    <geom fromto="0 0 0 0 0 -0.4"/>
    <geom class="visual"/>
    <body name="f0_distal" pos="0 0 -0.4">
      <joint name="f0_j1" axis="0 1 0"/>
      <geom fromto="0 0 0 0 0 -0.3"/>
      <site name="f0_tip" pos="0 0 -0.3"/>
    </body>
  </body>
  <body name="f1_proximal" pos="-0.2 0.12 0" childclass="back">
    <joint name="f1_j0"/>
    <geom fromto="0 0 0 0 0 -0.4"/>
    <body name="f1_distal" pos="0 0 -0.4">
      <joint name="f1_j1"/>
      <geom fromto="0 0 0 0 0 -0.3"/>
      <site name="f1_tip" pos="0 0 -0.3"/>
    </body>
  </body>
  <include file="finger2.xml"/>
</mujocoinclude>
