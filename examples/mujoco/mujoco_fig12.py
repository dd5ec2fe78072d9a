#!/usr/bin/env python3
"""fig12-arm-disk-pi with MuJoCo as the plant and forcenav's ArmController in the loop.

The paper's 3-link arm (Sec. 6.2) in fig05's world, in MJCF (fig12_arm.xml, next to this
file): MuJoCo integrates the arm at 10 kHz; forcenav.ArmController runs at 1 kHz
(zero-order hold) on MuJoCo's joint angles and rates and the tip's contact force, and
returns the joint torques. The same scenario (with the same 2 mm link capsules,
robot.arm.link_radius = 0.002) is run in forcenav's own simulator beside it.

Run with no arguments:  python examples/mujoco/mujoco_fig12.py
Needs numpy, mujoco and forcenav (python/); plots into examples/mujoco/out/ when matplotlib
is installed. Exits 1 when a criterion fails (issue 14, "What it must show" 1): the arm
converges in MuJoCo with its two episodes (disk, then Π), each ended by the guard, and the
tip's K_eff = force/penetration is forcenav's 1e4 N/m ± 5 % (MuJoCo's solref rescaled, see
Plant).
"""

from __future__ import annotations

import os
import sys
import time

import mujoco
import numpy as np

import forcenav

HERE = os.path.dirname(os.path.abspath(__file__))
MJCF = os.path.join(HERE, "fig12_arm.xml")
SCENARIO = "fig12-arm-disk-pi"
# The MJCF's capsules: forcenav's arm plant with the same radius (it only changes the plant).
SET = {"robot.arm.link_radius": 0.002}
SUBSTEPS = 10  # MuJoCo steps per control period: 10 kHz under a 1 kHz controller
DISK_CENTER = np.array([0.535, 0.36])


def obstacle_of(x_hit) -> str:
    """"disk" or "Π": the obstacle an episode's hit point lies on."""
    return "disk" if np.linalg.norm(np.asarray(x_hit) - DISK_CENTER) < 0.06 else "Π"


class Plant:
    """The MJCF arm and what its sensors read: joint encoders and the tip's force sensor."""

    def __init__(self, q0, stiffness, calibrate=True):
        self.model = mujoco.MjModel.from_xml_path(MJCF)
        gid = lambda name: mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, name)
        self.tip = gid("tip")
        self.links = {gid("link1"): 1, gid("link2"): 2, gid("link3"): 3}
        self.tip_body = self.model.geom_bodyid[self.tip]
        # A negative solref stiffness k gives K_eff = k / w, w = the translational
        # body_invweight0 of the contact's body (MuJoCo's diagonal approximation, computed
        # once at qpos0 = the arm stretched along x, not the configuration's effective mass):
        # for link 3 w = 0.2885 /kg, so the MJCF's -1e4 is K_eff = 3.47e4 N/m at the tip.
        # Scaling k by w gives the tip forcenav's world.stiffness along the whole path.
        self.invweight = float(self.model.body_invweight0[self.tip_body][0])
        self.solref_k = -stiffness * self.invweight if calibrate else float(self.model.geom_solref[self.tip][0])
        self.model.geom_solref[:, 0] = self.solref_k
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = q0
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._f6 = np.zeros(6)
        self._jacp = np.zeros((3, self.model.nv))
        self.link_pen = {1: 0.0, 2: 0.0, 3: 0.0}  # contacts the tip sensor cannot see

    def tip_state(self):
        """Tip position and velocity (m, m/s), world axes."""
        p = self.data.geom_xpos[self.tip].copy()
        mujoco.mj_jac(self.model, self.data, self._jacp, None, p, self.tip_body)
        return p[:2], (self._jacp @ self.data.qvel)[:2]

    def contact(self):
        """(force the tip exerts on the obstacles (N, world axes), tip penetration (m),
        effective mass along the tip contact's normal (kg) or NaN).

        contact.frame rows are world axes, row 0 the normal from geom1 to geom2;
        mj_contactForce rotated by frame.T is the force on geom2. Link contacts are recorded
        (their penetration) but not sensed, as in forcenav's plant.
        """
        m, d = self.model, self.data
        on_tip = np.zeros(3)
        pen, m_eff = 0.0, float("nan")
        for i in range(d.ncon):
            c = d.contact[i]
            g = c.geom2 if c.geom2 in self.links or c.geom2 == self.tip else c.geom1
            if g in self.links:
                self.link_pen[self.links[g]] = max(self.link_pen[self.links[g]], -c.dist)
                continue
            if g != self.tip:
                continue
            mujoco.mj_contactForce(m, d, i, self._f6)
            f_world = c.frame.reshape(3, 3).T @ self._f6[:3]
            on_tip += f_world if c.geom2 == self.tip else -f_world
            if -c.dist > pen:
                pen = -c.dist
                n = c.frame[:3]
                mujoco.mj_jac(m, d, self._jacp, None, c.pos, self.tip_body)
                jn = n @ self._jacp
                minv_jn = np.zeros(m.nv)
                mujoco.mj_solveM(m, d, minv_jn.reshape(1, -1), jn.reshape(1, -1))
                m_eff = 1.0 / float(jn @ minv_jn)
        return -on_tip[:2], pen, m_eff

    def step(self, tau):
        self.data.ctrl[:] = tau
        mujoco.mj_step(self.model, self.data, nstep=SUBSTEPS)


def run_mujoco():
    spec = forcenav.show(SCENARIO, set=SET)
    sim = spec["sim"]
    ctl = forcenav.ArmController(SCENARIO, set=SET)
    plant = Plant(ctl.q0, spec["world"]["stiffness"])
    assert abs(plant.model.opt.timestep * SUBSTEPS - ctl.period) < 1e-12
    assert np.allclose(plant.tip_state()[0], ctl.tip_position(ctl.q0), atol=1e-12), \
        "the MJCF arm's tip is not forcenav's"
    goal, rate = ctl.goal, sim["control_rate"]
    steps = int(round(sim["horizon"] * rate))
    rec = {k: [] for k in ("t", "x", "y", "f", "pen", "m_eff", "mode", "episode")}
    episodes, t_conv, prev_mode = [], None, "free"
    for k in range(steps + 1):
        t = k / rate
        q, qd = plant.data.qpos.copy(), plant.data.qvel.copy()
        x, v = plant.tip_state()
        f, pen, m_eff = plant.contact()
        tau = ctl.step(t, q, qd, f)
        mode = ctl.mode
        if mode != prev_mode:
            tr = ctl.info["transition"]
            if tr == "hit":
                episodes.append({"t_hit": t, "x_hit": x, "obstacle": obstacle_of(x),
                                 "t_exit": None, "exit_cause": None})
            else:
                episodes[-1]["t_exit"], episodes[-1]["exit_cause"] = t, tr
            prev_mode = mode
        for key, val in (("t", t), ("x", x[0]), ("y", x[1]), ("f", float(np.hypot(*f))),
                         ("pen", pen), ("m_eff", m_eff),
                         ("mode", 1 if mode == "contact" else 0), ("episode", ctl.episode)):
            rec[key].append(val)
        if (mode == "free" and np.linalg.norm(x - goal) < sim["converge_tol"]
                and np.linalg.norm(v) < sim["converge_speed"]):
            t_conv = t
            break
        plant.step(tau)
    for e in episodes:
        if e["exit_cause"] is None:
            e["exit_cause"] = "converged" if t_conv is not None else "horizon"
    return {k: np.asarray(v) for k, v in rec.items()}, episodes, t_conv, plant, ctl


def run_forcenav():
    r = forcenav.run(SCENARIO, set=SET)
    tr = r.trajectory
    out = {"t": tr["t"], "x": tr["x"], "y": tr["y"], "f": tr["f"], "pen": tr["penetration"],
           "mode": tr["mode"].astype(int), "episode": tr["episode"].astype(int)}
    episodes = [{"t_hit": e["t_hit"], "x_hit": (e["x_hit"], e["y_hit"]),
                 "obstacle": obstacle_of((e["x_hit"], e["y_hit"])), "t_exit": e["t_exit"],
                 "exit_cause": e["exit_cause"]} for e in r.events]
    return out, episodes, r.summary["t_converged"], r


def median_force_error(rec, episode, f_d):
    sel = (rec["episode"] == episode) & (rec["mode"] == 1)
    return float(np.median(np.abs(rec["f"][sel] - f_d))) if sel.any() else float("nan")


def fmt(x, spec="{:.3f}"):
    return "—" if x is None or (isinstance(x, float) and np.isnan(x)) else spec.format(x)


def main() -> int:
    t0 = time.perf_counter()
    mj, mj_ep, mj_conv, plant, ctl = run_mujoco()
    wall = time.perf_counter() - t0
    fn, fn_ep, fn_conv, fn_run = run_forcenav()
    f_d = forcenav.show(SCENARIO)["controller"]["f_d"]
    stiffness = forcenav.show(SCENARIO)["world"]["stiffness"]
    sel = mj["pen"] > 1e-5
    k_path = mj["f"][sel] / mj["pen"][sel]

    rows = [("quantity", "MuJoCo", "forcenav", "criterion")]
    rows.append(("episodes", " → ".join(e["obstacle"] for e in mj_ep),
                 " → ".join(e["obstacle"] for e in fn_ep), "disk → Π"))
    for i in range(max(len(mj_ep), len(fn_ep))):
        a = mj_ep[i] if i < len(mj_ep) else {}
        b = fn_ep[i] if i < len(fn_ep) else {}
        rows.append((f"episode {i + 1} hit (s)", fmt(a.get("t_hit")), fmt(b.get("t_hit")), ""))
        rows.append((f"episode {i + 1} exit (s)", fmt(a.get("t_exit")), fmt(b.get("t_exit")), ""))
        rows.append((f"episode {i + 1} exit cause", str(a.get("exit_cause")),
                     str(b.get("exit_cause")), "guard"))
        rows.append((f"episode {i + 1} median |f − f_d| (N)",
                     fmt(median_force_error(mj, i + 1, f_d), "{:.5f}"),
                     fmt(median_force_error(fn, i + 1, f_d), "{:.5f}"), ""))
    rows.append(("converged at (s)", fmt(mj_conv), fmt(fn_conv), "converges"))
    rows.append(("peak tip force at the samples (N)", fmt(float(mj["f"].max())),
                 fmt(float(fn_run.trajectory["f_true"].max())), ""))
    rows.append(("peak tip penetration (mm)", fmt(1e3 * float(mj["pen"].max())),
                 fmt(1e3 * float(fn["pen"].max())), ""))
    fn_links = {u["link"]: u["max_penetration"] for u in fn_run.summary.get("unsensed_contacts") or []}
    for j in (1, 2, 3):
        rows.append((f"link {j} unsensed penetration (mm)", fmt(1e3 * plant.link_pen[j]),
                     fmt(1e3 * fn_links.get(j, 0.0)), ""))
    if k_path.size:
        rows.append(("K_eff at the tip: median [min, max] (N/m)",
                     f"{np.median(k_path):.0f} [{k_path.min():.0f}, {k_path.max():.0f}]",
                     f"{stiffness:g}", f"{stiffness:g} ± 5 %"))
        rows.append(("tip effective mass m_eff (kg)",
                     f"{np.median(mj['m_eff'][sel]):.3f} [{mj['m_eff'][sel].min():.3f}, "
                     f"{mj['m_eff'][sel].max():.3f}]", "—", ""))
        rows.append(("solref stiffness used (1e4 × body_invweight0)", f"{plant.solref_k:.1f}",
                     "—", f"MJCF's -1e4 ⇒ K_eff {stiffness / plant.invweight:.0f}"))
    rows.append(("touched points (null-space memory)", str(ctl.touched_points),
                 str(fn_run.summary.get("touched_points")), ""))
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    print(f"{SCENARIO}: MuJoCo {mujoco.__version__} at 10000 Hz under forcenav.ArmController at "
          f"{1 / ctl.period:.0f} Hz (MuJoCo loop {wall:.1f} s wall)")
    for j, r in enumerate(rows):
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))
        if j == 0:
            print("  ".join("-" * w[i] for i in range(4)))

    failures = []
    if mj_conv is None:
        failures.append("the arm did not converge in MuJoCo")
    if [e["obstacle"] for e in mj_ep] != ["disk", "Π"]:
        failures.append("MuJoCo's episodes are not disk → Π: "
                        + " → ".join(e["obstacle"] for e in mj_ep))
    for i, e in enumerate(mj_ep):
        if e["exit_cause"] != "guard":
            failures.append(f"MuJoCo episode {i + 1} ended by {e['exit_cause']}, not the guard")
    if not (k_path.size and abs(np.median(k_path) - stiffness) <= 0.05 * stiffness):
        failures.append(f"K_eff at the tip is not {stiffness:g} ± 5 %")
    plot(mj, fn, f_d)
    if failures:
        print("FAIL: " + "; ".join(failures))
        return 1
    print("ok: every criterion holds")
    return 0


def plot(mj, fn, f_d):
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
    a.set_aspect("equal")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.legend()
    a.set_title("fig12-arm-disk-pi: tip path")
    b.plot(fn["t"], fn["f"], label="forcenav", lw=1)
    b.plot(mj["t"], mj["f"], "--", label="MuJoCo", lw=1)
    b.axhline(f_d, color="k", lw=0.5)
    b.set_ylim(0, 3 * f_d)
    b.set_xlabel("t (s)")
    b.set_ylabel("‖f‖ at the tip (N)")
    b.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig12_mujoco.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
