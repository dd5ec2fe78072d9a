<!-- forcenav's fig05-disk-pi world (scenarios/paper/fig05-disk-pi.toml) in MuJoCo.

     The robot: a 1 kg body on two slide joints (x, y) in the horizontal plane, no gravity;
     its collision geometry a sphere of radius r = 2 mm. forcenav's robot is a point, so every
     obstacle is shrunk by r: the sphere touches a shrunk obstacle exactly when its centre
     reaches the true surface, and the penetration is the point's.
       disk: centre (0.535, 0.36), radius 0.035 - r = 0.033 (a cylinder along z)
       Pi:   three capsules of radius 0.01 - r = 0.008 on the segments of the scenario.
     MuJoCo has no smooth union: forcenav blends the Pi's capsules (group, blend = 0.01 m), so
     its inner corners are rounded fillets; here they are the sharp intersections of two
     capsules (and the outer corners are the capsules' own caps, as in forcenav).

     Contact: frictionless (condim = 1), solref = "-1e4 -0": a spring of 1e4 per kg of
     effective mass and no damping (negative solref values are stiffness and damping
     directly), solimp with dmin = dmax = 0.01: a small constant impedance. On the 1 kg body
     K_eff = force / penetration is measured by mujoco_fig05.py (≈ 1e4 N/m, forcenav's
     world.stiffness).
     MuJoCo steps at 10 kHz (timestep 1e-4 s) with its default semi-implicit Euler integrator
     (forcenav integrates its own plant by RK4; RK4 here gives the same table to 1 ms and
     0.1 N at 4x the cost); the controller runs at 1 kHz. -->
<mujoco model="forcenav-fig05-disk-pi">
  <option timestep="1e-4" gravity="0 0 0" integrator="Euler"/>
  <default>
    <geom condim="1" solref="-1e4 -0" solimp="0.01 0.01 0.001 0.5 2" friction="0 0 0"/>
  </default>
  <worldbody>
    <geom name="disk" type="cylinder" pos="0.535 0.36 0" size="0.033 0.05" contype="0" conaffinity="1"/>
    <geom name="pi_bottom" type="capsule" fromto="0.32 0.55 0 0.44 0.55 0" size="0.008" contype="0" conaffinity="1"/>
    <geom name="pi_top" type="capsule" fromto="0.32 0.66 0 0.44 0.66 0" size="0.008" contype="0" conaffinity="1"/>
    <geom name="pi_side" type="capsule" fromto="0.44 0.55 0 0.44 0.66 0" size="0.008" contype="0" conaffinity="1"/>
    <body name="robot" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-4 1e-4 1e-4"/>
      <geom name="robot" type="sphere" size="0.002" contype="1" conaffinity="0" mass="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="ux" joint="x" gear="1"/>
    <motor name="uy" joint="y" gear="1"/>
  </actuator>
</mujoco>
