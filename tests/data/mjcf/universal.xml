<!-- A finger with a universal knuckle, as the Shadow hand's: two hinges at one point in two
     bodies (a zero-length link between them), the first about +x, the second about +y, then
     two links; its base tilted by an axisangle in degrees (MJCF's default unit). -->
<mujoco model="universal">
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.04 0.01 0.05" pos="0 0 0.05"/>
      <body name="knuckle" pos="0.01 0 0.1" axisangle="0 0 1 10">
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>
        <joint name="u_j3" axis="1 0 0" range="-20 20"/>
        <body name="proximal">
          <joint name="u_j2" axis="0 1 0" range="0 90"/>
          <geom type="capsule" size="0.01 0.02" pos="0 0 0.02"/>
          <body name="distal" pos="0 0 0.04">
            <joint name="u_j1" axis="0 1 0" range="0 90"/>
            <geom type="capsule" size="0.008 0.015" pos="0 0 0.015"/>
            <site name="u_tip" pos="0 0 0.03"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
