#!/usr/bin/env python3
"""fig05-disk-pi with MuJoCo as the plant and forcenav's Controller in the loop.

The world of scenarios/paper/fig05-disk-pi.toml (a disk, then a Π opening toward −x, the goal
inside the Π) in MJCF (fig05_point_mass.xml, next to this file): MuJoCo integrates a 1 kg
point robot at 10 kHz; forcenav.Controller runs at 1 kHz (zero-order hold) on MuJoCo's
position, velocity and contact force. The same scenario is then run in forcenav's own
simulator, and the two are printed side by side.

Run with no arguments:  python examples/mujoco/mujoco_fig05.py
Needs numpy, mujoco and forcenav (python/); plots into examples/mujoco/out/ when matplotlib
is installed. Exits 1 when a criterion fails (issue 14, "What it must show" 1): the same
episode sequence (disk, then Π), hit times within 5 %, convergence time within 10 %, every
exit by the guard, median |f − f_d| ≤ 0.01 N in the Π episode, and K_eff = 1e4 N/m ± 5 %.
"""

from __future__ import annotations

import os
import sys
import time

import mujoco
import numpy as np

import forcenav

HERE = os.path.dirname(os.path.abspath(__file__))
MJCF = os.path.join(HERE, "fig05_point_mass.xml")
SCENARIO = "fig05-disk-pi"
SUBSTEPS = 10  # MuJoCo steps per control period: 10 kHz under a 1 kHz controller
DISK_CENTER = np.array([0.535, 0.36])  # the scenario's disk, to name each episode's obstacle


def obstacle_of(x_hit) -> str:
    """"disk" or "Π": the obstacle an episode's hit point lies on."""
    return "disk" if np.linalg.norm(np.asarray(x_hit) - DISK_CENTER) < 0.05 else "Π"


class Plant:
    """The MJCF model and what its robot senses: position, velocity, contact force."""

    def __init__(self, start):
        self.model = mujoco.MjModel.from_xml_path(MJCF)
        self.data = mujoco.MjData(self.model)
        self.robot_geom = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "robot")
        self.data.qpos[:] = start
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._f6 = np.zeros(6)

    def contact(self):
        """(force the robot exerts on the obstacles in world axes (N), deepest penetration (m)).

        MuJoCo's contact.frame rows are world axes, row 0 the normal from geom1 to geom2, and
        mj_contactForce (rotated by frame.T) is the force on geom2: the force on the robot is
        that when the robot is geom2 and its negative when it is geom1; the robot exerts
        minus the force on it.
        """
        d = self.data
        on_robot = np.zeros(3)
        pen = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if self.robot_geom not in (c.geom1, c.geom2):
                continue
            mujoco.mj_contactForce(self.model, d, i, self._f6)
            f_world = c.frame.reshape(3, 3).T @ self._f6[:3]
            on_robot += f_world if c.geom2 == self.robot_geom else -f_world
            pen = max(pen, -c.dist)
        return -on_robot[:2], pen

    def step(self, u):
        """The command u (N) held over one control period."""
        self.data.ctrl[:] = u
        mujoco.mj_step(self.model, self.data, nstep=SUBSTEPS)


def run_mujoco():
    """The closed loop in MuJoCo; returns a dict of arrays and the episodes."""
    spec = forcenav.show(SCENARIO)
    sim = spec["sim"]
    ctl = forcenav.Controller(SCENARIO)
    plant = Plant(ctl.start)
    assert abs(plant.model.opt.timestep * SUBSTEPS - ctl.period) < 1e-12
    goal = ctl.goal
    rate = sim["control_rate"]
    steps = int(round(sim["horizon"] * rate))
    rec = {k: [] for k in ("t", "x", "y", "vx", "vy", "f", "pen", "mode", "episode")}
    episodes = []
    t_conv = None
    prev_mode = "free"
    for k in range(steps + 1):
        t = k / rate  # t_k = k / rate exactly, as forcenav's loop
        x = plant.data.qpos[:2].copy()
        v = plant.data.qvel[:2].copy()
        f, pen = plant.contact()
        u = ctl.step(t, x, v, f)
        mode = ctl.mode
        if mode != prev_mode:
            tr = ctl.info["transition"]
            if tr == "hit":
                episodes.append({"t_hit": t, "x_hit": x, "obstacle": obstacle_of(x),
                                 "t_exit": None, "exit_cause": None})
            else:
                episodes[-1]["t_exit"] = t
                episodes[-1]["exit_cause"] = tr
            prev_mode = mode
        for key, val in (("t", t), ("x", x[0]), ("y", x[1]), ("vx", v[0]), ("vy", v[1]),
                         ("f", float(np.hypot(*f))), ("pen", pen),
                         ("mode", 1 if mode == "contact" else 0), ("episode", ctl.episode)):
            rec[key].append(val)
        if (mode == "free" and np.linalg.norm(x - goal) < sim["converge_tol"]
                and np.linalg.norm(v) < sim["converge_speed"]):
            t_conv = t
            break
        plant.step(u)
    out = {k: np.asarray(v) for k, v in rec.items()}
    for e in episodes:
        if e["exit_cause"] is None:
            e["exit_cause"] = "converged" if t_conv is not None else "horizon"
    return out, episodes, t_conv


def run_forcenav():
    """forcenav's own simulation of the same scenario."""
    r = forcenav.run(SCENARIO)
    tr = r.trajectory
    out = {"t": tr["t"], "x": tr["x"], "y": tr["y"], "f": tr["f"], "pen": tr["penetration"],
           "mode": tr["mode"].astype(int), "episode": tr["episode"].astype(int)}
    episodes = [{"t_hit": e["t_hit"], "x_hit": (e["x_hit"], e["y_hit"]),
                 "obstacle": obstacle_of((e["x_hit"], e["y_hit"])), "t_exit": e["t_exit"],
                 "exit_cause": e["exit_cause"]} for e in r.events]
    return out, episodes, r.summary["t_converged"], r


def median_force_error(rec, episode, f_d):
    """Median |f − f_d| (N) over the contact-mode samples of episode `episode` (1-based)."""
    sel = (rec["episode"] == episode) & (rec["mode"] == 1)
    return float(np.median(np.abs(rec["f"][sel] - f_d))) if sel.any() else float("nan")


def k_eff(rec, min_pen=1e-5):
    """Median force / penetration (N/m) over the samples in contact deeper than min_pen."""
    sel = rec["pen"] > min_pen
    return float(np.median(rec["f"][sel] / rec["pen"][sel])) if sel.any() else float("nan")


def fmt(x, spec="{:.3f}"):
    return "—" if x is None or (isinstance(x, float) and np.isnan(x)) else spec.format(x)


def main() -> int:
    t0 = time.perf_counter()
    mj, mj_ep, mj_conv = run_mujoco()
    wall_mj = time.perf_counter() - t0
    fn, fn_ep, fn_conv, fn_run = run_forcenav()
    f_d = forcenav.show(SCENARIO)["controller"]["f_d"]
    k_mj, k_fn = k_eff(mj), k_eff(fn)
    stiffness = forcenav.show(SCENARIO)["world"]["stiffness"]

    rows = [("quantity", "MuJoCo", "forcenav", "criterion")]
    rows.append(("episodes", " → ".join(e["obstacle"] for e in mj_ep),
                 " → ".join(e["obstacle"] for e in fn_ep), "same sequence"))
    n = max(len(mj_ep), len(fn_ep))
    for i in range(n):
        a = mj_ep[i] if i < len(mj_ep) else {}
        b = fn_ep[i] if i < len(fn_ep) else {}
        rows.append((f"episode {i + 1} hit (s)", fmt(a.get("t_hit")), fmt(b.get("t_hit")),
                     "within 5 %"))
        rows.append((f"episode {i + 1} exit (s)", fmt(a.get("t_exit")), fmt(b.get("t_exit")), ""))
        rows.append((f"episode {i + 1} exit cause", str(a.get("exit_cause")),
                     str(b.get("exit_cause")), "guard"))
        rows.append((f"episode {i + 1} median |f − f_d| (N)",
                     fmt(median_force_error(mj, i + 1, f_d), "{:.5f}"),
                     fmt(median_force_error(fn, i + 1, f_d), "{:.5f}"),
                     "≤ 0.01 in the Π episode" if b.get("obstacle") == "Π" else ""))
    rows.append(("converged at (s)", fmt(mj_conv), fmt(fn_conv), "within 10 %"))
    rows.append(("peak force at the samples (N)", fmt(float(mj["f"].max())),
                 fmt(float(fn_run.trajectory["f_true"].max())), ""))
    rows.append(("peak penetration at the samples (mm)", fmt(1e3 * float(mj["pen"].max())),
                 fmt(1e3 * float(fn["pen"].max())), ""))
    rows.append(("K_eff = force/penetration (N/m)", fmt(k_mj, "{:.1f}"), fmt(k_fn, "{:.1f}"),
                 f"{stiffness:g} ± 5 %"))
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    print(f"{SCENARIO}: MuJoCo {mujoco.__version__} at {1 / 1e-4:.0f} Hz under forcenav.Controller "
          f"at {1 / forcenav.Controller(SCENARIO).period:.0f} Hz (MuJoCo loop {wall_mj:.1f} s wall)")
    for j, r in enumerate(rows):
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))
        if j == 0:
            print("  ".join("-" * w[i] for i in range(4)))

    failures = []
    if [e["obstacle"] for e in mj_ep] != [e["obstacle"] for e in fn_ep] or \
            [e["obstacle"] for e in fn_ep] != ["disk", "Π"]:
        failures.append("the episode sequence is not disk → Π in both")
    for i, (a, b) in enumerate(zip(mj_ep, fn_ep)):
        if abs(a["t_hit"] - b["t_hit"]) > 0.05 * b["t_hit"]:
            failures.append(f"episode {i + 1}: hit at {a['t_hit']} s, forcenav {b['t_hit']} s (> 5 %)")
    if mj_conv is None or fn_conv is None or abs(mj_conv - fn_conv) > 0.10 * fn_conv:
        failures.append(f"convergence at {mj_conv} s, forcenav {fn_conv} s (not within 10 %)")
    for name, eps in (("MuJoCo", mj_ep), ("forcenav", fn_ep)):
        for i, e in enumerate(eps):
            if e["exit_cause"] != "guard":
                failures.append(f"{name} episode {i + 1} ended by {e['exit_cause']}, not the guard")
    for i, b in enumerate(fn_ep):
        if b["obstacle"] == "Π" and not median_force_error(mj, i + 1, f_d) <= 0.01:
            failures.append(f"MuJoCo Π episode: median |f − f_d| = "
                            f"{median_force_error(mj, i + 1, f_d):.4f} N > 0.01 N")
    if not abs(k_mj - stiffness) <= 0.05 * stiffness:
        failures.append(f"K_eff = {k_mj:.1f} N/m is not {stiffness:g} ± 5 %")

    plot(mj, fn, f_d)
    if failures:
        print("FAIL: " + "; ".join(failures))
        return 1
    print("ok: every criterion holds")
    return 0


def plot(mj, fn, f_d):
    """Path and force of both simulations, when matplotlib is installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    out = os.environ.get("FORCENAV_MUJOCO_OUT", os.path.join(HERE, "out"))
    os.makedirs(out, exist_ok=True)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    th = np.linspace(0, 2 * np.pi, 200)
    a.fill(0.535 + 0.035 * np.cos(th), 0.36 + 0.035 * np.sin(th), color="0.8")
    for (p, q) in (((0.32, 0.55), (0.44, 0.55)), ((0.32, 0.66), (0.44, 0.66)),
                   ((0.44, 0.55), (0.44, 0.66))):
        a.plot([p[0], q[0]], [p[1], q[1]], color="0.8", lw=8, solid_capstyle="round")
    a.plot(fn["x"], fn["y"], label="forcenav", lw=1.5)
    a.plot(mj["x"], mj["y"], "--", label="MuJoCo", lw=1.2)
    a.plot([0.6], [0.25], "ko", ms=4)
    a.plot([0.37], [0.6], "k*", ms=8)
    a.set_aspect("equal")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.legend()
    a.set_title("fig05-disk-pi: path")
    b.plot(fn["t"], fn["f"], label="forcenav", lw=1)
    b.plot(mj["t"], mj["f"], "--", label="MuJoCo", lw=1)
    b.axhline(f_d, color="k", lw=0.5)
    b.set_ylim(0, 3 * f_d)
    b.set_xlabel("t (s)")
    b.set_ylabel("‖f‖ (N)")
    b.legend()
    b.set_title("measured contact force (f_d = %g N)" % f_d)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig05_mujoco.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
