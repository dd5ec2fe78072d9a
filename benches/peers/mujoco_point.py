#!/usr/bin/env python3
"""MuJoCo peer of forcenav's point-mass plant substep (issue 12, "point-mass plant substep
vs MuJoCo"): seconds per mj_step of fig05's world, per phase.

Install: python3 -m venv target/peers-venv
         target/peers-venv/bin/pip install mujoco==4.0.0   # pinned in python/requirements-test.txt
Run:     target/peers-venv/bin/python benches/peers/mujoco_point.py [--steps 200000] [--json]

The model is examples/mujoco/fig05_point_mass.xml, unchanged: a 1 kg body on two slide
joints, a 2 mm sphere against fig05's disk and Π (three capsules; obstacles shrunk by the
sphere's radius, so the sphere's centre is forcenav's point), frictionless soft contact
(condim = 1, solref = "-1e4 -0" ⇒ K_eff ≈ 1e4 N/m on the 1 kg body, solimp constant 0.01),
dt = 1e-4 s, MuJoCo's default integrator (Euler) and solver (Newton). Each phase is timed
with mujoco.mj_step(m, d, nstep=1000) per chunk (mjtime.py), median per step over
`--steps` steps (≥ 1e5), and is the same state as forcenav's bench
(crates/forcenav-sim/benches/plant.rs):

- free: the start of fig05, (0.6, 0.25), moving at (−0.03, 0.05) m/s, no command — outside
  every obstacle's bounding box;
- pi_box: fig05's goal (0.37, 0.6) at rest, inside the Π's bounding box (forcenav queries
  the Π there), no contact;
- pi_contact: 0.1 mm into the underside of the Π's bottom bar, at (0.38, 0.5401), sliding at
  (−0.007, 0) m/s (fig05's Π episode slides at ≈ 7 mm/s), the command holding the press —
  one contact.

Each chunk is checked to stay in its phase (no contact, or exactly the one sphere–bar contact).
"""
import argparse
import json
import os
import sys

import mujoco

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mjtime  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MJCF = os.path.join(ROOT, "examples", "mujoco", "fig05_point_mass.xml")

PHASES = {
    "free": ((0.6, 0.25), (-0.03, 0.05), False),
    "pi_box": ((0.37, 0.6), (0.0, 0.0), False),
    "pi_contact": ((0.38, 0.5401), (-0.007, 0.0), True),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=200_000, help="timed steps per phase")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    m = mujoco.MjModel.from_xml_path(MJCF)
    d = mujoco.MjData(m)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER and m.opt.timestep == 1e-4
    assert m.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    out = {"mujoco": mujoco.__version__}
    for name, (x, v, touching) in PHASES.items():
        ctrl = mjtime.holding_ctrl(m, d, x, v) if touching else [0.0, 0.0]

        def check(m, d, touching=touching):
            c = mjtime.contacts(m, d)
            if touching:
                return None if c == [("pi_bottom", "robot")] or c == [("robot", "pi_bottom")] else c
            return None if not c else c

        # the phase must hold at its start too
        mujoco.mj_resetData(m, d)
        d.qpos[:] = x
        d.qvel[:] = v
        mujoco.mj_forward(m, d)
        assert check(m, d) is None, (name, mjtime.contacts(m, d))
        med, n = mjtime.time_phase(m, d, x, v, ctrl, check, a.steps)
        out[name] = {"median_s_per_step": med, "steps": n}
    if a.json:
        print(json.dumps(out))
    else:
        for k, r in out.items():
            if k != "mujoco":
                print(f"{k:12s} {r['median_s_per_step'] * 1e9:8.1f} ns per mj_step ({r['steps']} steps)")


if __name__ == "__main__":
    main()
