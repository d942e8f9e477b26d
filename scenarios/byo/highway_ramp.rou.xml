<routes>
  <vType id="car" length="4.5" width="1.8" carFollowModel="Krauss" speedDev="0.1"/>
  <vType id="truck" length="12.0" width="2.5" vClass="truck" maxSpeed="23" speedDev="0.05"/>
  <route id="r_main" edges="m1 m2 m3 m4"/>
  <route id="r_ramp" edges="ramp m2 m3 m4"/>
  <flow id="main" type="car" route="r_main" begin="0" end="3600" vehsPerHour="2400"
        departLane="random" departSpeed="desired"/>
  <flow id="main_truck" type="truck" route="r_main" begin="0" end="3600" vehsPerHour="300"
        departLane="0" departSpeed="desired"/>
  <flow id="ramp" type="car" route="r_ramp" begin="0" end="3600" vehsPerHour="500"
        departLane="0" departSpeed="desired"/>
</routes>
