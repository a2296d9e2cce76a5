<!-- examples/data/hands/bh8_class.urdf written in MJCF: classes per link kind (joint ranges,
     box geoms), the URDF's rpy as fixed-axis euler angles (eulerseq="XYZ"), the spread and
     the distal joints coupled by <equality><joint polycoef>, the third finger's fixed knuckle
     a body without a joint. The palm body is the URDF's palm frame (the base cylinder below
     it), so the two files give one hand frame. -->
<mujoco model="bh8_class">
  <compiler angle="radian" eulerseq="XYZ"/>
  <default>
    <joint axis="0 0 -1"/>
    <default class="knuckle">
      <joint range="0 3.1416"/>
      <geom type="box" size="0.025 0.01 0.01" pos="-0.025 0 0.017"/>
    </default>
    <default class="proximal">
      <joint range="0 2.44"/>
      <geom type="box" size="0.035 0.01 0.01" pos="-0.035 0 0"/>
    </default>
    <default class="distal">
      <joint range="0 0.84"/>
      <geom type="box" size="0.0275 0.01 0.01" pos="-0.0275 0 0"/>
    </default>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="cylinder" size="0.045 0.0126" pos="0 0 -0.0126"/>
      <body name="finger_1_knuckle" pos="-0.025 0 0" euler="0 0 1.5708" childclass="knuckle">
        <joint name="j11"/>
        <geom/>
        <body name="finger_1_proximal" pos="-0.05 0 0.0339" euler="1.5708 0 0" childclass="proximal">
          <joint name="j12"/>
          <geom/>
          <body name="finger_1_distal" pos="-0.069936 0.003 0" childclass="distal">
            <joint name="j13"/>
            <geom/>
            <site name="finger_1_tip" pos="-0.055 0 0"/>
          </body>
        </body>
      </body>
      <body name="finger_2_knuckle" pos="0.025 0 0" euler="0 0 1.5708" childclass="knuckle">
        <joint name="j21" axis="0 0 1"/>
        <geom/>
        <body name="finger_2_proximal" pos="-0.05 0 0.0339" euler="1.5708 0 0" childclass="proximal">
          <joint name="j22"/>
          <geom/>
          <body name="finger_2_distal" pos="-0.069936 0.003 0" childclass="distal">
            <joint name="j23"/>
            <geom/>
            <site name="finger_2_tip" pos="-0.055 0 0"/>
          </body>
        </body>
      </body>
      <body name="finger_3_knuckle" euler="0 0 -1.570796327" childclass="knuckle">
        <geom/>
        <body name="finger_3_proximal" pos="-0.05 0 0.0339" euler="1.5708 0 0" childclass="proximal">
          <joint name="j32"/>
          <geom/>
          <body name="finger_3_distal" pos="-0.069936 0.003 0" childclass="distal">
            <joint name="j33"/>
            <geom/>
            <site name="finger_3_tip" pos="-0.055 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="j21" joint2="j11" polycoef="0 1"/>
    <joint joint1="j13" joint2="j12" polycoef="0 0.3442622950819672"/>
    <joint joint1="j23" joint2="j22" polycoef="0 0.3442622950819672"/>
    <joint joint1="j33" joint2="j32" polycoef="0 0.3442622950819672"/>
  </equality>
  <actuator>
    <motor joint="j11"/>
    <motor joint="j12"/>
    <motor joint="j22"/>
    <motor joint="j32"/>
  </actuator>
</mujoco>
