<!-- Actuators as MuJoCo transmits them: a geared motor, one on a coupled follower, one on a
     fixed tendon over a coupled group, one on a one-joint tendon (negative coefficient). -->
<mujoco model="actuators">
  <compiler angle="radian"/>
  <default>
    <geom type="capsule" size="0.01"/>
    <joint axis="0 1 0" range="-0.5 1.5"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.03 0.03 0.005"/>
      <body name="a0" pos="0.02 0 0.01">
        <joint name="a_j0"/>
        <geom fromto="0 0 0 0 0 0.05"/>
        <body name="a1" pos="0 0 0.05">
          <joint name="a_j1"/>
          <geom fromto="0 0 0 0 0 0.04"/>
          <body name="a2" pos="0 0 0.04">
            <joint name="a_j2" range="-0.4 1.2"/>
            <geom fromto="0 0 0 0 0 0.03"/>
            <site name="a_tip" pos="0 0 0.03"/>
          </body>
        </body>
      </body>
      <body name="b0" pos="-0.02 0 0.01">
        <joint name="b_j0"/>
        <geom fromto="0 0 0 0 0 0.05"/>
        <body name="b1" pos="0 0 0.05">
          <joint name="b_j1"/>
          <geom fromto="0 0 0 0 0 0.04"/>
          <body name="b2" pos="0 0 0.04">
            <joint name="b_j2"/>
            <geom fromto="0 0 0 0 0 0.03"/>
            <site name="b_tip" pos="0 0 0.03"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="a_j2" joint2="a_j1" polycoef="0.1 0.5 0 0 0"/>
    <joint joint1="b_j2" joint2="b_j1" polycoef="0 1 0 0 0"/>
  </equality>
  <tendon>
    <fixed name="t_b">
      <joint joint="b_j1" coef="0.5"/>
      <joint joint="b_j2" coef="0.25"/>
    </fixed>
    <fixed name="t_b0">
      <joint joint="b_j0" coef="-2"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="m_a0" joint="a_j0" gear="2" forcerange="-1 1"/>
    <motor name="m_a2" joint="a_j2"/>
    <motor name="m_b" tendon="t_b" gear="3" forcerange="-1 2"/>
    <position name="p_b0" tendon="t_b0" kp="5"/>
  </actuator>
</mujoco>
