<mujoco>
  <default>
    <joint range="-0.7853981633974483 3.141592653589793"/>
    <geom type="capsule" size="0.025"/>
    <default class="back">
      <joint axis="0 -1 0"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" type="sphere" size="0.5"/>
    </default>
  </default>
</mujoco>
