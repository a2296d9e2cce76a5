<mujocoinclude>
  <actuator>
    <motor joint="f0_j0"/>
    <motor joint="f0_j1"/>
    <motor joint="f1_j0"/>
    <motor joint="f1_j1"/>
    <motor joint="f2_j0"/>
    <motor joint="f2_j1"/>
  </actuator>
</mujocoinclude>
