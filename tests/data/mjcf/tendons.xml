<!-- Fixed tendons as the Shadow hand uses them, on a two-finger planar hand (fingers along
     -z, joints about +y, links 0.4 and 0.3 m, capsules 0.025 m), in radians:
     - finger a: its distal joint a_j1 has no actuator; the tendon "tie" (0.01 q_a_j1 -
       0.012 q_a_j0 within +-0.001) ties it to a_j0, as the Shadow's T_FFJ1c ties FFJ0;
       "wide" over both joints never binds within their ranges and is dropped; "stop" over
       a_j0 alone (0.02 q within [-0.01, 0.03]) narrows its range to [-0.5, 1.5];
     - finger b: both joints driven, "band" (0.01 q_b_j1 - 0.01 q_b_j0 within +-0.003) binds
       and stays a tendon of the hand;
     - a wrist joint above the palm with its own tendon and actuator: not the hand's;
     - a_j0's actuator force-limited to [-0.5, 0.6] N m (a torque range), b_j0's range not
       limited. -->
<mujoco model="tendons">
  <compiler angle="radian"/>
  <default>
    <joint axis="0 1 0" range="-0.7853981633974483 3.141592653589793"/>
    <geom type="capsule" size="0.025"/>
    <tendon limited="true"/>
  </default>
  <worldbody>
    <body name="forearm">
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <joint name="wrist" axis="1 0 0" range="-0.5 0.5"/>
      <body name="palm">
        <body name="a_proximal" pos="0.2 0 0">
          <joint name="a_j0"/>
          <geom fromto="0 0 0 0 0 -0.4"/>
          <body name="a_distal" pos="0 0 -0.4">
            <joint name="a_j1"/>
            <geom fromto="0 0 0 0 0 -0.3"/>
            <site name="a_tip" pos="0 0 -0.3"/>
          </body>
        </body>
        <body name="b_proximal" pos="-0.2 0 0">
          <joint name="b_j0" axis="0 -1 0"/>
          <geom fromto="0 0 0 0 0 -0.4"/>
          <body name="b_distal" pos="0 0 -0.4">
            <joint name="b_j1" axis="0 -1 0"/>
            <geom fromto="0 0 0 0 0 -0.3"/>
            <site name="b_tip" pos="0 0 -0.3"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="tie" range="-0.001 0.001">
      <joint joint="a_j1" coef="0.01"/>
      <joint joint="a_j0" coef="-0.012"/>
    </fixed>
    <fixed name="wide" range="-1 1">
      <joint joint="a_j0" coef="0.001"/>
      <joint joint="a_j1" coef="0.001"/>
    </fixed>
    <fixed name="stop" range="-0.01 0.03">
      <joint joint="a_j0" coef="0.02"/>
    </fixed>
    <fixed name="band" range="-0.003 0.003">
      <joint joint="b_j1" coef="0.01"/>
      <joint joint="b_j0" coef="-0.01"/>
    </fixed>
    <fixed name="wrist_t" range="-0.01 0.01">
      <joint joint="wrist" coef="0.02"/>
    </fixed>
  </tendon>
  <actuator>
    <motor joint="wrist"/>
    <motor joint="a_j0" forcerange="-0.5 0.6"/>
    <motor joint="b_j0" forcelimited="false" forcerange="-1 1"/>
    <motor joint="b_j1"/>
  </actuator>
</mujoco>
