<?xml version="1.0"?>
<!-- a thesis humanoid with every kind of limit, a mass and sites -->
<Humanoid>
  <author>strider fuzz seed</author>
  <name>Seed</name>
  <center value="0 0 1"/>
  <Joint name="HumanoidRoot" center="0 0 4" limitx="-0.5 0.5" limity="-1 1" limitz="-0.1 0.1">
    <Segment name="pelvis" mass="10"/>
    <Joint name="l_hip" center="0.5 0 3.9" llimit="-1 -0.5 -0.2" ulimit="1 0.5 0.2">
      <Joint name="l_knee" center="0.5 0 2" limitx="0 2.5">
        <Joint name="l_ankle" center="0.5 0 0.3">
          <Site name="l_toe" center="0.5 0.6 0"/>
        </Joint>
      </Joint>
    </Joint>
  </Joint>
</Humanoid>
