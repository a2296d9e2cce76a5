<!-- tests/data/mjcf/paper_hand.xml with its fingers placed through <frame>s: a translating
     frame around the first finger, a turning one (180 degrees about z, twice: the identity)
     with a childclass around the other two, and a site inside a frame. It must read as
     paper_hand.xml does. -->
<mujoco model="paper_hand">
  <compiler angle="radian"/>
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
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -2"/>
    <body name="palm">
      <frame pos="0.15 0 0">
      <body name="f0_proximal" pos="0.05 0 0">
        <joint name="f0_j0" axis="0 1 0"/>
        <geom fromto="0 0 0 0 0 -0.4"/>
        <geom class="visual"/>
        <body name="f0_distal" pos="0 0 -0.4">
          <joint name="f0_j1" axis="0 1 0"/>
          <geom fromto="0 0 0 0 0 -0.3"/>
          <frame pos="0 0 -0.1"><site name="f0_tip" pos="0 0 -0.2"/></frame>
        </body>
      </body>
      </frame>
      <frame euler="0 0 3.141592653589793" childclass="back">
      <frame euler="0 0 3.141592653589793">
      <body name="f1_proximal" pos="-0.2 0.12 0">
        <joint name="f1_j0"/>
        <geom fromto="0 0 0 0 0 -0.4"/>
        <body name="f1_distal" pos="0 0 -0.4">
          <joint name="f1_j1"/>
          <geom fromto="0 0 0 0 0 -0.3"/>
          <site name="f1_tip" pos="0 0 -0.3"/>
        </body>
      </body>
      <body name="f2_proximal" pos="-0.2 -0.12 0">
        <joint name="f2_j0"/>
        <geom fromto="0 0 0 0 0 -0.4"/>
        <body name="f2_distal" pos="0 0 -0.4">
          <joint name="f2_j1"/>
          <geom fromto="0 0 0 0 0 -0.3"/>
          <site name="f2_tip" pos="0 0 -0.3"/>
        </body>
      </body>
      </frame>
      </frame>
    </body>
    <body name="object" pos="0 0 -0.3">
      <freejoint/>
      <geom type="sphere" size="0.2"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="f0_j0"/>
    <motor joint="f0_j1"/>
    <motor joint="f1_j0"/>
    <motor joint="f1_j1"/>
    <motor joint="f2_j0"/>
    <motor joint="f2_j1"/>
  </actuator>
</mujoco>
