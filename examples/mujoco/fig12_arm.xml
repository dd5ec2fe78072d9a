<!-- forcenav's fig12-arm-disk-pi world (scenarios/paper/fig12-arm-disk-pi.toml) in MuJoCo:
     the paper's 3-link planar arm (Sec. 6.2) in fig05's world.

     The arm: base at the origin, three hinge joints about z (relative angles, as forcenav's),
     links of 0.4, 0.3 and 0.1 m, each a 1 kg uniform rod (centre of mass at mid-length,
     I_zz = m l^2 / 12 about it; the other two axes do not move in the plane), horizontal
     plane, no gravity, no joint damping.
     Collision: every link is a capsule of radius r = 2 mm around its segment, and the tip a
     sphere of radius r at the end of link 3 (link 3's capsule stops 2r short of the tip so
     that the tip sphere carries the contacts at the end: the only contacts the force sensor
     measures, as forcenav's plant counts a contact on link 3 within r of the tip as the
     tip's). forcenav's arm plant is capsules of radius robot.arm.link_radius around the links,
     so the reference simulation is run with robot.arm.link_radius = 0.002: the obstacles are
     then the scenario's own, not shrunk (a sphere of radius r touching a body shrunk by r is
     the model of a *point*; here both simulators model the same 2 mm capsules).
       disk: centre (0.535, 0.36), radius 0.035 (a cylinder along z)
       Pi:   three capsules of radius 0.01; MuJoCo has no smooth union (forcenav blends them
             with blend = 0.01 m, rounding the junctions), here the junctions are sharp.
     Links do not collide with each other (forcenav's plant has no self-contact either).

     Contact: frictionless (condim = 1), solref = "-1e4 -0", constant impedance 0.01, as in
     fig05_point_mass.xml. A negative solref stiffness is per kg of MuJoCo's approximate
     effective mass 1/body_invweight0, computed once at qpos0 (the arm stretched along x):
     1/0.2885 = 3.47 kg for link 3, so "-1e4" here is K_eff = 3.47e4 N/m at the tip along the
     whole path (measured), not the arm's true inertia along the normal (0.29-0.38 kg there).
     mujoco_fig12.py scales the stiffness by body_invweight0 (-2885) to give the tip
     forcenav's 1e4 N/m, and measures it.
     MuJoCo steps at 10 kHz (timestep 1e-4 s) with its default semi-implicit Euler integrator
     (forcenav integrates its own plant by RK4; RK4 here gives the same table to 1 ms and
     0.1 N at 4x the cost); the controller runs at 1 kHz. -->
<mujoco model="forcenav-fig12-arm-disk-pi">
  <option timestep="1e-4" gravity="0 0 0" integrator="Euler"/>
  <default>
    <geom condim="1" solref="-1e4 -0" solimp="0.01 0.01 0.001 0.5 2" friction="0 0 0" mass="0"/>
    <joint type="hinge" axis="0 0 1" damping="0" armature="0"/>
  </default>
  <worldbody>
    <geom name="disk" type="cylinder" pos="0.535 0.36 0" size="0.035 0.05" contype="0" conaffinity="1"/>
    <geom name="pi_bottom" type="capsule" fromto="0.32 0.55 0 0.44 0.55 0" size="0.01" contype="0" conaffinity="1"/>
    <geom name="pi_top" type="capsule" fromto="0.32 0.66 0 0.44 0.66 0" size="0.01" contype="0" conaffinity="1"/>
    <geom name="pi_side" type="capsule" fromto="0.44 0.55 0 0.44 0.66 0" size="0.01" contype="0" conaffinity="1"/>
    <body name="link1" pos="0 0 0">
      <joint name="q1"/>
      <inertial pos="0.2 0 0" mass="1" diaginertia="1e-9 0.0133333333333333 0.0133333333333333"/>
      <geom name="link1" type="capsule" fromto="0 0 0 0.4 0 0" size="0.002" contype="1" conaffinity="0"/>
      <body name="link2" pos="0.4 0 0">
        <joint name="q2"/>
        <inertial pos="0.15 0 0" mass="1" diaginertia="1e-9 0.0075 0.0075"/>
        <geom name="link2" type="capsule" fromto="0 0 0 0.3 0 0" size="0.002" contype="1" conaffinity="0"/>
        <body name="link3" pos="0.3 0 0">
          <joint name="q3"/>
          <inertial pos="0.05 0 0" mass="1" diaginertia="1e-9 0.000833333333333333 0.000833333333333333"/>
          <geom name="link3" type="capsule" fromto="0 0 0 0.096 0 0" size="0.002" contype="1" conaffinity="0"/>
          <geom name="tip" type="sphere" pos="0.1 0 0" size="0.002" contype="1" conaffinity="0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="tau1" joint="q1" gear="1"/>
    <motor name="tau2" joint="q2" gear="1"/>
    <motor name="tau3" joint="q3" gear="1"/>
  </actuator>
</mujoco>
