"""Timing of MuJoCo steps per phase, shared by mujoco_point.py and mujoco_arm.py.

Install: python3 -m venv target/peers-venv && target/peers-venv/bin/pip install mujoco==4.0.0
(the version pinned in python/requirements-test.txt).

A phase is a state (qpos, qvel, ctrl) that must stay in its contact situation: every chunk
of 1000 steps starts from that state (restored outside the timed region, with mj_forward so
that the warm start is the state's own), is stepped by one `mujoco.mj_step(m, d,
nstep=1000)` call — no Python per step — and is checked afterwards (`check(m, d)` must
return None, else the phase is refused: the chunk left its situation). The per-step time of
a chunk is its wall time / 1000; a phase's figure is the median over its chunks.
"""
import statistics
import time

import mujoco

CHUNK = 1000


def time_phase(m, d, qpos, qvel, ctrl, check, steps=200_000, warmup=5):
    """Median seconds per mj_step over `steps` steps (chunks of 1000) from the given state."""
    chunks = max(steps // CHUNK, 1)
    per_step = []
    for k in range(warmup + chunks):
        mujoco.mj_resetData(m, d)
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        d.ctrl[:] = ctrl
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter_ns()
        mujoco.mj_step(m, d, nstep=CHUNK)
        t1 = time.perf_counter_ns()
        why = check(m, d)
        if why is not None:
            raise SystemExit(f"FAIL: the phase left its contact situation in chunk {k}: {why}")
        if k >= warmup:
            per_step.append((t1 - t0) * 1e-9 / CHUNK)
    return statistics.median(per_step), chunks * CHUNK


def contacts(m, d):
    """Names of the geom pairs in contact now."""
    out = []
    for i in range(d.ncon):
        c = d.contact[i]
        out.append(
            (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom1),
             mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom2))
        )
    return out


def holding_ctrl(m, d, qpos, qvel, iterations=20):
    """Actuator controls (gear 1 motors on every joint) that cancel the constraint force at
    the state: iterated, since MuJoCo's soft contact force depends on the applied force."""
    ctrl = [0.0] * m.nu
    for _ in range(iterations):
        mujoco.mj_resetData(m, d)
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        d.ctrl[:] = ctrl
        mujoco.mj_forward(m, d)
        ctrl = [-float(x) for x in d.qfrc_constraint]
    return ctrl
