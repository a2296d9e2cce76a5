<mujocoinclude>
  <body name="f2_proximal" pos="-0.2 -0.12 0" childclass="back">
    <joint name="f2_j0"/>
    <geom fromto="0 0 0 0 0 -0.4"/>
    <body name="f2_distal" pos="0 0 -0.4">
      <joint name="f2_j1"/>
      <geom fromto="0 0 0 0 0 -0.3"/>
      <site name="f2_tip" pos="0 0 -0.3"/>
    </body>
  </body>
</mujocoinclude>
