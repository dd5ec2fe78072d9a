#!/usr/bin/env python3
"""MuJoCo peer of forcenav's 3-link arm plant substep (issue 12, "3-link arm plant substep vs
MuJoCo's 3-link arm"): seconds per mj_step of the paper's 3R arm in fig05's world, per phase.

Install: python3 -m venv target/peers-venv
         target/peers-venv/bin/pip install mujoco==4.0.0   # pinned in python/requirements-test.txt
Run:     target/peers-venv/bin/python benches/peers/mujoco_arm.py [--steps 200000] [--json]

The model is examples/mujoco/fig12_arm.xml, unchanged apart from the tip stiffness scaling
that examples/mujoco/mujoco_fig12.py applies (solref stiffness × body_invweight0 of link 3,
so that the tip's K_eff is forcenav's 1e4 N/m): fig12's arm (links 0.4, 0.3, 0.1 m, 1 kg
uniform rods, hinge joints about z, no gravity, no damping), its links 2 mm capsules and the
tip a 2 mm sphere, fig05's disk and Π, frictionless soft contact (condim = 1), dt = 1e-4 s,
MuJoCo's default integrator (Euler) and solver (Newton). forcenav's side
(crates/forcenav-sim/benches/plant.rs) runs fig12-arm-disk-pi with
robot.arm.link_radius = 0.002, the same capsules, as mujoco_fig12.py's reference run does.

Phases, the same states as forcenav's bench:
- free: fig12's start configuration q0 (tip at (0.6, 0.25)), at rest, no torque;
- contact: the tip 0.1 mm into the disk, link 3 pointing at the disk's centre from the base's
  side (contact_configuration below), at rest, the torques holding the press — one contact,
  tip–disk.

Timed with mujoco.mj_step(m, d, nstep=1000) per chunk (mjtime.py), median per step over
`--steps` steps; each chunk is checked to stay in its phase.
"""
import argparse
import json
import math
import os
import sys

import mujoco

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mjtime  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MJCF = os.path.join(ROOT, "examples", "mujoco", "fig12_arm.xml")

# fig12's q0 (forcenav.ArmController("fig12-arm-disk-pi").q0: the tip at start (0.6, 0.25))
Q0 = (1.0083220881027088, -1.307342592020303, 0.29902050391759416)
LINKS = (0.4, 0.3, 0.1)
DISK = (0.535, 0.36, 0.035)
RADIUS = 0.002  # link capsules and tip sphere
DEPTH = 1e-4


def contact_configuration():
    """Joint angles (relative) putting the tip DEPTH into the disk, link 3 along the line from
    the base to the disk's centre, elbow as in q0 (q2 < 0). Same formula in plant.rs."""
    cx, cy, r = DISK
    th = math.atan2(cy, cx)
    reach = math.hypot(cx, cy) - (r + RADIUS - DEPTH)
    wx, wy = (reach - LINKS[2]) * math.cos(th), (reach - LINKS[2]) * math.sin(th)
    l1, l2 = LINKS[0], LINKS[1]
    c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    q2 = -math.acos(c2)
    q1 = math.atan2(wy, wx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return (q1, q2, th - q1 - q2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=200_000, help="timed steps per phase")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    m = mujoco.MjModel.from_xml_path(MJCF)
    tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tip")
    m.geom_solref[:, 0] = -1e4 * float(m.body_invweight0[m.geom_bodyid[tip]][0])
    d = mujoco.MjData(m)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER and m.opt.timestep == 1e-4
    assert m.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    # the tip where Q0 puts it
    mujoco.mj_resetData(m, d)
    d.qpos[:] = Q0
    mujoco.mj_forward(m, d)
    assert math.hypot(d.geom_xpos[tip][0] - 0.6, d.geom_xpos[tip][1] - 0.25) < 1e-9
    qc = contact_configuration()
    out = {"mujoco": mujoco.__version__}
    for name, q, touching in (("free", Q0, False), ("contact", qc, True)):
        ctrl = mjtime.holding_ctrl(m, d, q, (0.0, 0.0, 0.0)) if touching else [0.0, 0.0, 0.0]

        def check(m, d, touching=touching):
            c = mjtime.contacts(m, d)
            if touching:
                return None if len(c) == 1 and sorted(c[0]) == ["disk", "tip"] else c
            return None if not c else c

        mujoco.mj_resetData(m, d)
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        assert check(m, d) is None, (name, mjtime.contacts(m, d))
        med, n = mjtime.time_phase(m, d, q, (0.0, 0.0, 0.0), ctrl, check, a.steps)
        out[name] = {"median_s_per_step": med, "steps": n}
    if a.json:
        print(json.dumps(out))
    else:
        for k, r in out.items():
            if k != "mujoco":
                print(f"{k:12s} {r['median_s_per_step'] * 1e9:8.1f} ns per mj_step ({r['steps']} steps)")


if __name__ == "__main__":
    main()
