<!-- One finger placed five ways (quat, axisangle, euler, xyaxes, zaxis), degrees (MJCF's
     default): each body's frame turns +90 degrees about x, so its joint axis +y becomes +z. -->
<mujoco>
  <compiler eulerseq="xyz"/>
  <worldbody>
    <body name="palm">
      <body name="a" pos="0.1 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
        <joint name="ja" axis="0 1 0" range="-45 90"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.01"/>
      </body>
      <body name="b" pos="0.2 0 0" axisangle="1 0 0 90">
        <joint name="jb" axis="0 1 0" range="-45 90"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.01"/>
      </body>
      <body name="c" pos="0.3 0 0" euler="90 0 0">
        <joint name="jc" axis="0 1 0" range="-45 90"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.01"/>
      </body>
      <body name="d" pos="0.4 0 0" xyaxes="1 0 0 0 0 1">
        <joint name="jd" axis="0 1 0" range="-45 90"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.01"/>
      </body>
      <body name="e" pos="0.5 0 0" zaxis="0 -1 0">
        <joint name="je" axis="0 1 0" range="-45 90"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.01"/>
      </body>
    </body>
  </worldbody>
</mujoco>
