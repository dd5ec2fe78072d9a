#!/usr/bin/env python3
"""fig05-3d with MuJoCo as the plant and forcenav's Controller in the loop, in space.

The world of scenarios/space/fig05-3d.toml (a sphere, then a 3-D Π — a U-channel of three
rounded boxes open toward −x, the goal in its pocket) as MJCF written at run time by
`forcenav export mjcf` (no hand-written XML): MuJoCo integrates a 1 kg point robot on three
slide joints at 10 kHz; forcenav.Controller runs at 1 kHz (zero-order hold) on MuJoCo's
position, velocity and contact force, all 3-vectors. The same scenario is then run in
forcenav's own simulator, as it is and on the geometry MuJoCo collides with (the boxes'
edges rounded by the robot sphere's 2 mm instead of 5 mm, no smooth union: see
`mujoco_geometry`), and the three are printed side by side.

Run with no arguments:  python examples/mujoco/mujoco_fig05_3d.py
Needs numpy, mujoco, forcenav (python/) and the forcenav CLI (FORCENAV_BIN, else
target/release/forcenav or target/debug/forcenav of this repository, else `forcenav` on
PATH). Writes fig05_3d_mujoco.json (the figures below) into FORCENAV_MUJOCO_OUT (default
examples/mujoco/out/), and fig05_3d_mujoco.png there when matplotlib is installed. Exits 1
when a criterion fails: MuJoCo's run converges, its episodes are forcenav's (the sphere,
then the Π, each on the obstacle MuJoCo's contact reports), every exit in both by the guard,
and the median |f − f_d| over MuJoCo's contact samples ≤ 0.01 N.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import mujoco
import numpy as np

import forcenav

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENARIO = os.path.join(ROOT, "scenarios", "space", "fig05-3d.toml")
SUBSTEPS = 10  # MuJoCo steps per control period: 10 kHz under a 1 kHz controller
SPHERE_CENTER = np.array([0.535, 0.36, 0.03])  # the scenario's sphere (radius 3.5 cm)
SPHERE_RADIUS = 0.035
ROBOT_RADIUS = 0.002  # the export's default robot sphere (`forcenav export mjcf --robot-radius`)


def forcenav_bin() -> str:
    """The forcenav CLI that writes the MJCF."""
    env = os.environ.get("FORCENAV_BIN")
    if env:
        return env
    for profile in ("release", "debug"):
        p = os.path.join(ROOT, "target", profile, "forcenav")
        if os.path.exists(p):
            return p
    p = shutil.which("forcenav")
    if p is None:
        sys.exit("mujoco_fig05_3d.py: no forcenav CLI (set FORCENAV_BIN or cargo build --release)")
    return p


def export_mjcf(out_dir: str) -> str:
    """`forcenav export mjcf` of the scenario into out_dir; the file's path."""
    path = os.path.join(out_dir, "fig05-3d.xml")
    p = subprocess.run([forcenav_bin(), "export", "mjcf", SCENARIO, "--out", path, "--force"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"forcenav export mjcf failed ({p.returncode}): {p.stderr}")
    return path


def obstacle_of_point(x_hit) -> str:
    """"sphere" or "Π": the obstacle a forcenav hit point lies on (within 1 cm of the sphere)."""
    return "sphere" if np.linalg.norm(np.asarray(x_hit) - SPHERE_CENTER) < SPHERE_RADIUS + 0.01 else "Π"


def obstacle_of_geom(name: str) -> str:
    """The obstacle of an exported geom: obstacle0 is the sphere, obstacle1_member* the Π."""
    return {"obstacle0": "sphere"}.get(name, "Π" if name.startswith("obstacle1") else name)


class Plant:
    """The exported model and what its robot senses: position, velocity, contact force."""

    def __init__(self, mjcf: str, start):
        self.model = mujoco.MjModel.from_xml_path(mjcf)
        self.data = mujoco.MjData(self.model)
        assert self.model.nq == 3 and self.model.nu == 3, "a body on three slide joints"
        self.robot_geom = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "robot")
        key = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, "start")
        mujoco.mj_resetDataKeyframe(self.model, self.data, key)
        assert np.array_equal(self.data.qpos, start), (self.data.qpos, start)
        mujoco.mj_forward(self.model, self.data)
        self._f6 = np.zeros(6)

    def contact(self):
        """(force the robot exerts on the obstacles in world axes (N), deepest penetration (m),
        names of the geoms it touches).

        As in mujoco_fig05.py: contact.frame's rows are world axes, row 0 the normal from geom1
        to geom2; mj_contactForce (rotated by frame.T) is the force on geom2.
        """
        d = self.data
        on_robot = np.zeros(3)
        pen = 0.0
        touched = []
        for i in range(d.ncon):
            c = d.contact[i]
            if self.robot_geom not in (c.geom1, c.geom2):
                continue
            mujoco.mj_contactForce(self.model, d, i, self._f6)
            f_world = c.frame.reshape(3, 3).T @ self._f6[:3]
            on_robot += f_world if c.geom2 == self.robot_geom else -f_world
            pen = max(pen, -c.dist)
            other = c.geom1 if c.geom2 == self.robot_geom else c.geom2
            touched.append(mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, other))
        return -on_robot, pen, touched

    def step(self, u):
        """The command u (N) held over one control period."""
        self.data.ctrl[:] = u
        mujoco.mj_step(self.model, self.data, nstep=SUBSTEPS)


def run_mujoco(mjcf: str):
    """The closed loop in MuJoCo on the exported model; (record of arrays, episodes, t_conv)."""
    sim = forcenav.show(SCENARIO)["sim"]
    ctl = forcenav.Controller(SCENARIO)
    assert ctl.dim == 3
    plant = Plant(mjcf, ctl.start)
    assert abs(plant.model.opt.timestep * SUBSTEPS - ctl.period) < 1e-12
    goal = ctl.goal
    rate = sim["control_rate"]
    steps = int(round(sim["horizon"] * rate))
    rec = {k: [] for k in ("t", "x", "f", "pen", "mode", "episode")}
    episodes = []
    t_conv = None
    prev_mode = "free"
    for k in range(steps + 1):
        t = k / rate  # t_k = k / rate exactly, as forcenav's loop
        x = plant.data.qpos[:3].copy()
        v = plant.data.qvel[:3].copy()
        f, pen, touched = plant.contact()
        u = ctl.step(t, x, v, f)
        mode = ctl.mode
        if mode != prev_mode:
            tr = ctl.info["transition"]
            if tr == "hit":
                names = sorted({obstacle_of_geom(g) for g in touched})
                episodes.append({"t_hit": t, "x_hit": x.tolist(), "obstacle": " + ".join(names),
                                 "t_exit": None, "exit_cause": None})
            else:
                episodes[-1]["t_exit"] = t
                episodes[-1]["exit_cause"] = tr
            prev_mode = mode
        rec["t"].append(t)
        rec["x"].append(x)
        rec["f"].append(float(np.linalg.norm(f)))
        rec["pen"].append(pen)
        rec["mode"].append(1 if mode == "contact" else 0)
        rec["episode"].append(ctl.episode)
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


def run_forcenav(set=None):
    """forcenav's own simulation of the same scenario (with `set` overrides)."""
    r = forcenav.run(SCENARIO, set=set)
    tr = r.trajectory
    out = {"t": tr["t"], "x": np.column_stack([tr["x"], tr["y"], tr["z"]]), "f": tr["f"],
           "pen": tr["penetration"], "mode": tr["mode"].astype(int),
           "episode": tr["episode"].astype(int)}
    episodes = []
    for e in r.events:
        x_hit = [e["x_hit"], e["y_hit"], e["z_hit"]]
        episodes.append({"t_hit": e["t_hit"], "x_hit": x_hit, "obstacle": obstacle_of_point(x_hit),
                         "t_exit": e["t_exit"], "exit_cause": e["exit_cause"]})
    return out, episodes, r.summary["t_converged"]


def mujoco_geometry(robot_radius=ROBOT_RADIUS):
    """`set` overrides that give forcenav's own run the obstacles MuJoCo collides with: each box
    of half extents h and rounding R as MuJoCo's box of half sizes h + R − r met by a sphere of
    radius r — in forcenav's point-robot terms inner half extents h + R − r, rounding r — and
    every group a plain union (blend 0: MuJoCo has no smooth union)."""
    sets = {}
    for i, o in enumerate(forcenav.show(SCENARIO)["world"]["obstacles"]):
        members = [(f"world.obstacles[{i}].members[{j}]", m) for j, m in enumerate(o.get("members", []))]
        if o["kind"] == "group":
            sets[f"world.obstacles[{i}].blend"] = 0.0
        else:
            members = [(f"world.obstacles[{i}]", o)]
        for key, m in members:
            if m["kind"] == "box":
                rounding = m.get("rounding", 0.0)
                sets[f"{key}.half_extents"] = [h + rounding - robot_radius for h in m["half_extents"]]
                sets[f"{key}.rounding"] = robot_radius
    return sets


def median_force_error(rec, f_d, episode=None):
    """Median |f − f_d| (N) over the contact-mode samples with a force sensed (of one episode,
    1-based, or all)."""
    sel = (rec["mode"] == 1) & (rec["f"] > 0)
    if episode is not None:
        sel &= rec["episode"] == episode
    return float(np.median(np.abs(rec["f"][sel] - f_d))) if sel.any() else float("nan")


def k_eff(rec, min_pen=1e-5):
    """Median force / penetration (N/m) over the samples in contact deeper than min_pen."""
    sel = rec["pen"] > min_pen
    return float(np.median(rec["f"][sel] / rec["pen"][sel])) if sel.any() else float("nan")


def fmt(x, spec="{:.3f}"):
    return "—" if x is None or (isinstance(x, float) and np.isnan(x)) else spec.format(x)


def criteria(mj_ep, mj_conv, fn_ep, fn_conv, mj_median):
    """What must hold; the failures, as text."""
    failures = []
    seq_mj = [e["obstacle"] for e in mj_ep]
    seq_fn = [e["obstacle"] for e in fn_ep]
    if seq_fn != ["sphere", "Π"] or seq_mj != seq_fn:
        failures.append(f"episodes: MuJoCo {seq_mj}, forcenav {seq_fn} (want sphere → Π in both)")
    for name, eps in (("MuJoCo", mj_ep), ("forcenav", fn_ep)):
        for i, e in enumerate(eps):
            if e["exit_cause"] != "guard":
                failures.append(f"{name} episode {i + 1} ended by {e['exit_cause']}, not the guard")
    if mj_conv is None:
        failures.append("MuJoCo's run did not converge")
    if fn_conv is None:
        failures.append("forcenav's run did not converge")
    if not mj_median <= 0.01:
        failures.append(f"MuJoCo: median |f − f_d| in contact = {mj_median:.4f} N > 0.01 N")
    return failures


def main() -> int:
    out_dir = os.environ.get("FORCENAV_MUJOCO_OUT", os.path.join(HERE, "out"))
    os.makedirs(out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        mjcf = export_mjcf(tmp)
        t0 = time.perf_counter()
        mj, mj_ep, mj_conv = run_mujoco(mjcf)
        wall_mj = time.perf_counter() - t0
    fn, fn_ep, fn_conv = run_forcenav()
    # forcenav on the geometry MuJoCo collides with: what is left of the difference is the
    # contact model's and the integrator's.
    _, geo_ep, geo_conv = run_forcenav(mujoco_geometry())
    spec = forcenav.show(SCENARIO)
    f_d = spec["controller"]["f_d"]
    stiffness = spec["world"]["stiffness"]
    mj_median, fn_median = median_force_error(mj, f_d), median_force_error(fn, f_d)

    rows = [("quantity", "MuJoCo", "forcenav", "forcenav, MuJoCo's geometry", "criterion")]
    rows.append(("episodes", " → ".join(e["obstacle"] for e in mj_ep),
                 " → ".join(e["obstacle"] for e in fn_ep),
                 " → ".join(e["obstacle"] for e in geo_ep), "sphere → Π (MuJoCo, forcenav)"))
    for i in range(max(len(mj_ep), len(fn_ep))):
        a = mj_ep[i] if i < len(mj_ep) else {}
        b = fn_ep[i] if i < len(fn_ep) else {}
        g = geo_ep[i] if i < len(geo_ep) else {}
        for what in ("hit", "exit"):
            rows.append((f"episode {i + 1} {what} (s)", fmt(a.get(f"t_{what}")),
                         fmt(b.get(f"t_{what}")), fmt(g.get(f"t_{what}")), ""))
        rows.append((f"episode {i + 1} exit cause", str(a.get("exit_cause")),
                     str(b.get("exit_cause")), str(g.get("exit_cause")), "guard"))
        rows.append((f"episode {i + 1} median |f − f_d| (N)",
                     fmt(median_force_error(mj, f_d, i + 1), "{:.5f}"),
                     fmt(median_force_error(fn, f_d, i + 1), "{:.5f}"), "", ""))
    rows.append(("median |f − f_d| in contact (N)", fmt(mj_median, "{:.5f}"),
                 fmt(fn_median, "{:.5f}"), "", "MuJoCo ≤ 0.01"))
    rows.append(("converged at (s)", fmt(mj_conv), fmt(fn_conv), fmt(geo_conv),
                 "MuJoCo converges"))
    rows.append(("peak force at the samples (N)", fmt(float(mj["f"].max())),
                 fmt(float(fn["f"].max())), "", ""))
    rows.append(("peak penetration at the samples (mm)", fmt(1e3 * float(mj["pen"].max())),
                 fmt(1e3 * float(fn["pen"].max())), "", ""))
    rows.append(("K_eff = force/penetration (N/m)", fmt(k_eff(mj), "{:.1f}"),
                 fmt(k_eff(fn), "{:.1f}"), "", f"world.stiffness {stiffness:g}"))
    w = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    print(f"fig05-3d: MuJoCo {mujoco.__version__} at {SUBSTEPS / forcenav.Controller(SCENARIO).period:.0f} Hz "
          f"on `forcenav export mjcf` under forcenav.Controller at "
          f"{1 / forcenav.Controller(SCENARIO).period:.0f} Hz (MuJoCo loop {wall_mj:.1f} s wall)")
    for j, r in enumerate(rows):
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)).rstrip())
        if j == 0:
            print("  ".join("-" * x for x in w))

    failures = criteria(mj_ep, mj_conv, fn_ep, fn_conv, mj_median)
    with open(os.path.join(out_dir, "fig05_3d_mujoco.json"), "w") as fh:
        json.dump({"mujoco": {"episodes": mj_ep, "t_converged": mj_conv,
                              "median_force_error": mj_median, "k_eff": k_eff(mj)},
                   "forcenav": {"episodes": fn_ep, "t_converged": fn_conv,
                                "median_force_error": fn_median, "k_eff": k_eff(fn)},
                   "forcenav_mujoco_geometry": {"episodes": geo_ep, "t_converged": geo_conv,
                                                "set": mujoco_geometry()},
                   "failures": failures}, fh, indent=2, ensure_ascii=False)
    plot(mj, fn, f_d, out_dir)
    if failures:
        print("FAIL: " + "; ".join(failures))
        return 1
    print("ok: every criterion holds")
    return 0


def plot(mj, fn, f_d, out_dir):
    """Path (seen from above and from the side) and force of both, when matplotlib is installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, (a, c, b) = plt.subplots(1, 3, figsize=(15, 4.5))
    th = np.linspace(0, 2 * np.pi, 200)
    a.fill(SPHERE_CENTER[0] + SPHERE_RADIUS * np.cos(th),
           SPHERE_CENTER[1] + SPHERE_RADIUS * np.sin(th), color="0.85")
    for (cx, cy, hx, hy) in ((0.38, 0.55, 0.065, 0.01), (0.38, 0.66, 0.065, 0.01),
                             (0.44, 0.605, 0.01, 0.065)):
        a.add_patch(plt.Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="0.85"))
    for ax, (i, j), title in ((a, (0, 1), "from above (x, y)"), (c, (0, 2), "from the side (x, z)")):
        ax.plot(fn["x"][:, i], fn["x"][:, j], label="forcenav", lw=1.5)
        ax.plot(mj["x"][:, i], mj["x"][:, j], "--", label="MuJoCo", lw=1.2)
        ax.plot([0.6], [[0.25, 0.05][j - 1]], "ko", ms=4)
        ax.plot([0.37], [[0.6, 0.0][j - 1]], "k*", ms=8)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("yz"[j - 1] + " (m)")
        ax.set_title(f"fig05-3d: path {title}")
        ax.legend()
    b.plot(fn["t"], fn["f"], label="forcenav", lw=1)
    b.plot(mj["t"], mj["f"], "--", label="MuJoCo", lw=1)
    b.axhline(f_d, color="k", lw=0.5)
    b.set_ylim(0, 3 * f_d)
    b.set_xlabel("t (s)")
    b.set_ylabel("‖f‖ (N)")
    b.legend()
    b.set_title("measured contact force (f_d = %g N)" % f_d)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig05_3d_mujoco.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
