<!-- tests/data/mjcf/paper_hand.xml split over included files: defaults from one file,
     fingers spliced inside the palm body from another (which itself includes the third
     finger, relative to its own directory), the actuators from a <mujocoinclude>, and the
     <compiler> after <worldbody>. It must read as paper_hand.xml does. -->
<mujoco model="included">
  <include file="parts/defaults.xml"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -2"/>
    <body name="palm">
      <include file="parts/fingers.xml"/>
    </body>
    <body name="object" pos="0 0 -0.3">
      <freejoint/>
      <geom type="sphere" size="0.2"/>
    </body>
  </worldbody>
  <include file="parts/actuators.xml"/>
  <compiler angle="radian"/>
</mujoco>
