<?xml version="1.0" ?>
<!-- The "Little" humanoid of Memisoglu (2003), Appendix A.2, with its joint
     hierarchy rebuilt the H-Anim way and every number kept as printed.
     Frame of this file: up is -z, forward is +x, the humanoid's left is -y.
     Limits are radians about this file's x, y and z axes. -->
<Humanoid>
  <author>Aydemir Memisoglu</author>
  <name>Little</name>
  <center value="0.0000 0.0000 0.0000"/>
  <Joint name="HumanoidRoot" center="0.1296 0.0000 -3.8563">
    <Joint name="sacroiliac" center="0.0075 0.0000 -4.2920">
      <Joint name="l_hip" center="-0.0005 -0.4446 -4.2920"
             limitx="-1.00 2.00" limity="-1.40 2.90" limitz="-1.40 1.30">
        <Joint name="l_knee" center="0.1441 -0.4446 -2.2778" limity="-3.00 0.00">
          <Joint name="l_ankle" center="-0.3444 -0.4446 -0.3070">
            <Joint name="l_midtarsal" center="0.1722 -0.4446 -0.0005"/>
          </Joint>
        </Joint>
      </Joint>
      <Joint name="r_hip" center="0.0136 0.4446 -4.2920"
             limitx="-1.00 2.00" limity="-1.40 2.90" limitz="-1.40 1.30">
        <Joint name="r_knee" center="0.1488 0.4446 -2.2993" limity="-3.00 0.00">
          <Joint name="r_ankle" center="-0.3585 0.4446 -0.3332">
            <Joint name="r_midtarsal" center="0.1722 0.4446 0.0000"/>
          </Joint>
        </Joint>
      </Joint>
    </Joint>
    <Joint name="vl5" center="-0.3632 -0.0000 -4.8458">
      <Joint name="vt6" center="-0.3744 -0.0000 -6.2893">
        <Joint name="vt1" center="-0.2811 -0.0000 -6.7971">
          <Joint name="vc4" center="-0.1393 -0.0000 -7.1298">
            <Joint name="skullbase" center="0.0104 -0.0000 -7.3858"/>
          </Joint>
          <Joint name="l_sternoclavicular" center="-0.2652 -0.3838 -6.5804">
            <Joint name="l_acromioclavicular" center="-0.2984 -0.4502 -6.4779">
              <Joint name="l_shoulder" center="-0.2811 -0.9496 -6.5280"
                     limitx="-1.00 3.00" limity="-1.70 3.10" limitz="-1.00 1.30">
                <Joint name="l_elbow" center="-0.4192 -0.9426 -5.1151" limity="0.00 3.00">
                  <Joint name="l_wrist" center="-0.3728 -0.9285 -3.8543"/>
                </Joint>
              </Joint>
            </Joint>
          </Joint>
          <Joint name="r_sternoclavicular" center="-0.2544 0.3248 -6.6328">
            <Joint name="r_acromioclavicular" center="-0.2877 0.3912 -6.4830">
              <Joint name="r_shoulder" center="-0.2521 0.8925 -6.5425"
                     limitx="-1.00 3.00" limity="-1.70 3.10" limitz="-1.00 1.30">
                <Joint name="r_elbow" center="-0.5892 1.9601 -6.3165" limity="0.00 3.00">
                  <Joint name="r_wrist" center="-0.2611 2.9274 -6.1421"/>
                </Joint>
              </Joint>
            </Joint>
          </Joint>
        </Joint>
      </Joint>
    </Joint>
  </Joint>
</Humanoid>
