<!-- Mesh geoms as MuJoCo places them: a mesh asset with a scale (and one from a class), under
     <compiler meshdir>, on each link of a two-joint finger at a geom pos and euler, beside a
     visual mesh that drops out and a capsule. -->
<mujoco model="mesh_hand">
  <compiler angle="radian" meshdir="meshes"/>
  <default>
    <default class="small">
      <mesh scale="0.5 0.5 0.5"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>
  <asset>
    <mesh name="wedge" file="wedge.obj" scale="1.5 1 0.8"/>
    <mesh name="wedge_small" class="small" file="wedge.obj"/>
  </asset>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.03 0.01 0.03"/>
      <body name="proximal" pos="0.01 0 0.04" euler="0.1 0 0">
        <joint name="m_j0" axis="1 0 0" range="-0.5 1.5"/>
        <geom type="mesh" mesh="wedge" pos="0.002 0.001 0.003" euler="0 0.2 0.3"/>
        <geom class="visual" type="mesh" mesh="wedge_small"/>
        <body name="distal" pos="0 0 0.05">
          <joint name="m_j1" axis="1 0 0" range="0 1.5"/>
          <geom type="mesh" mesh="wedge_small" pos="0 0 0.004" quat="0.9 0.1 0.2 0.1"/>
          <geom type="capsule" size="0.004 0.01" pos="0 0 0.02"/>
          <site name="m_tip" pos="0 0 0.03"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
