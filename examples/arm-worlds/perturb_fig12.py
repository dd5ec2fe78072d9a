#!/usr/bin/env python3
"""Arm worlds derived from fig12 by hand-made perturbations (issue 16), and their outcomes.

Writes N scenario files into OUT/worlds/ (fig12's arm, start pose and gains; the disk and Π
moved, resized and rotated, 1-4 extra disks and capsules, goals near the edge of reach and near
the base, obstacles a link meets before the tip, an enclosed goal), runs each under the
configurations named on the command line with `forcenav run`, and prints one table row per
world and a count per configuration.

    python3 examples/arm-worlds/perturb_fig12.py --forcenav target/release/forcenav \
        --out /tmp/arm-worlds --n 30 --seed 16

Configurations (each a list of --set overrides on top of the file, which selects
`preset = "paper-robust"`):
    paper-robust   the file as written
    h6             paper-robust + the issue-16 arm options (bounded null space, limits, stall)
    default        preset = "default" (every new default of the workspace)
    default-torque preset = "default" with robot.arm.sensing = "tip+torque"
    default-tip    preset = "default" with robot.arm.sensing = "tip"
"""
import argparse
import json
import math
import os
import random
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FIG12 = os.path.join(HERE, "..", "..", "scenarios", "paper", "fig12-arm-disk-pi.toml")

CONFIGS = {
    "paper-robust": [],
    "h6": [
        'robot.arm.null_space="bounded"',
        "robot.arm.limits=true",
        "sim.stall_time=10.0",
    ],
    "default": ['controller.preset="default"'],
    "default-torque": ['controller.preset="default"', 'robot.arm.sensing="tip+torque"'],
    "default-tip": ['controller.preset="default"', 'robot.arm.sensing="tip"'],
}


def disk(c, r):
    return f'[[world.obstacles]]\nkind = "disk"\ncenter = [{c[0]:.4f}, {c[1]:.4f}]\nradius = {r:.4f}\n'


def capsule(a, b, r):
    return (
        f'[[world.obstacles]]\nkind = "capsule"\na = [{a[0]:.4f}, {a[1]:.4f}]\n'
        f"b = [{b[0]:.4f}, {b[1]:.4f}]\nradius = {r:.4f}\n"
    )


def pi_group(center, w, h, angle, closed=False):
    """fig12's Π (three capsules, blend 0.01) centred at `center`, w × h, rotated."""
    ca, sa = math.cos(angle), math.sin(angle)

    def p(x, y):
        return (center[0] + ca * x - sa * y, center[1] + sa * x + ca * y)

    x0, x1, y0, y1 = -w / 2, w / 2, -h / 2, h / 2
    segs = [((x0, y0), (x1, y0)), ((x0, y1), (x1, y1)), ((x1, y0), (x1, y1))]
    if closed:
        segs.append(((x0, y0), (x0, y1)))
    mem = ",\n".join(
        f'  {{ kind = "capsule", a = [{p(*a)[0]:.4f}, {p(*a)[1]:.4f}], b = [{p(*b)[0]:.4f}, {p(*b)[1]:.4f}], radius = 0.01 }}'
        for a, b in segs
    )
    return f'[[world.obstacles]]\nkind = "group"\nblend = 0.01\nmembers = [\n{mem},\n]\n'


def world(k, rng):
    """The k-th world: (name, goal, obstacle TOML)."""
    fam = k % 6
    goal = [0.375, 0.6]
    obs = []
    dc = [0.535 + rng.uniform(-0.05, 0.05), 0.36 + rng.uniform(-0.04, 0.04)]
    dr = rng.uniform(0.025, 0.05)
    pc = [0.38 + rng.uniform(-0.03, 0.03), 0.605 + rng.uniform(-0.03, 0.03)]
    ang = rng.uniform(-0.5, 0.5)
    if fam == 0:  # disk and Π moved, resized, rotated
        name = "moved"
        obs += [disk(dc, dr), pi_group(pc, rng.uniform(0.1, 0.14), rng.uniform(0.1, 0.13), ang)]
        goal = [pc[0] - 0.005, pc[1]]
    elif fam == 1:  # extra disks and capsules
        name = "extra"
        obs += [disk(dc, dr), pi_group([0.38, 0.605], 0.12, 0.11, 0.0)]
        for _ in range(rng.randint(1, 4)):
            if rng.random() < 0.5:
                c = [rng.uniform(0.2, 0.7), rng.uniform(0.1, 0.7)]
                obs.append(disk(c, rng.uniform(0.015, 0.04)))
            else:
                a = [rng.uniform(0.2, 0.7), rng.uniform(0.1, 0.7)]
                t = rng.uniform(0, math.pi)
                L = rng.uniform(0.04, 0.1)
                obs.append(capsule(a, [a[0] + L * math.cos(t), a[1] + L * math.sin(t)], 0.01))
    elif fam == 2:  # goal near the edge of reach
        name = "edge"
        t = rng.uniform(0.4, 1.2)
        rr = rng.uniform(0.74, 0.79)
        goal = [rr * math.cos(t), rr * math.sin(t)]
        obs += [disk(dc, dr), disk([0.8 * goal[0], 0.8 * goal[1] + 0.02], rng.uniform(0.02, 0.04))]
    elif fam == 3:  # goal near the base
        name = "near-base"
        t = rng.uniform(0.3, 1.4)
        rr = rng.uniform(0.12, 0.2)
        goal = [rr * math.cos(t), rr * math.sin(t)]
        obs += [disk(dc, dr), disk([0.33, 0.2 + rng.uniform(-0.03, 0.03)], rng.uniform(0.02, 0.035))]
    elif fam == 4:  # obstacles a link meets before the tip
        name = "link-first"
        obs += [pi_group([0.38, 0.605], 0.12, 0.11, 0.0)]
        # Beside link 1 on the side it sweeps to (the base joint turns counter-clockwise as
        # the tip goes up and left; link 1 starts at 1.008 rad): met by a link, not the tip.
        rho, delta = rng.uniform(0.15, 0.35), rng.uniform(0.2, 0.45)
        c = [rho * math.cos(1.008 + delta), rho * math.sin(1.008 + delta)]
        obs.append(disk(c, rng.uniform(0.015, 0.03)))
        obs.append(disk(dc, dr))
    else:  # enclosed goal (a closed box) or a nearly closed one
        name = "enclosed"
        closed = rng.random() < 0.5
        obs += [disk(dc, dr), pi_group([0.38, 0.605], 0.12, 0.11, 0.0, closed=closed)]
        name += "-closed" if closed else "-open"
    return f"w{k:02d}-{name}", goal, "\n".join(obs)


def make(k, rng, out):
    src = open(FIG12).read()
    name, goal, obs = world(k, rng)
    head, rest = src.split("[[world.obstacles]]", 1)
    tail = rest[rest.index("[field]"):]
    head = re.sub(r"^name = .*$", f'name = "{name}"', head, flags=re.M)
    head = re.sub(r"^goal = .*$", f"goal = [{goal[0]:.4f}, {goal[1]:.4f}]", head, flags=re.M)
    path = os.path.join(out, "worlds", name + ".toml")
    with open(path, "w") as f:
        f.write(head + obs + "\n" + tail)
    return name, path


def run(fn, path, sets, out):
    cmd = [fn, "run", path, "--out", out, "--force"] + [a for s in sets for a in ("--set", s)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode == 2:
        msg = p.stderr.strip().splitlines()
        field = next((l for l in msg if "invalid scenario" in l), msg[0] if msg else "")
        return {"termination": "invalid", "detail": field.strip()}
    s = json.load(open(os.path.join(out, "summary.json")))
    ev = open(os.path.join(out, "events.csv")).read().splitlines()[1:]
    exits = [l.rsplit(",", 1)[1] for l in ev]
    saf = s.get("safety") or {}
    return {
        "termination": s["termination"],
        "detail": s["termination_detail"],
        "t": s["sim_time"],
        "exits": exits,
        "rate": max(saf.get("peak_joint_rate", [0])),
        "tip_f": saf.get("peak_tip_force", 0),
        "link_pen": saf.get("max_link_penetration", 0),
        "broken": saf.get("broken", []),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--forcenav", default="target/release/forcenav")
    ap.add_argument("--out", default="/tmp/arm-worlds")
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--configs", default="paper-robust,h6,default")
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "worlds"), exist_ok=True)
    rng = random.Random(a.seed)
    configs = a.configs.split(",")
    counts = {c: {} for c in configs}
    results = {}
    for k in range(a.n):
        name, path = make(k, rng, a.out)
        row = [name]
        for c in configs:
            r = run(a.forcenav, path, CONFIGS[c], os.path.join(a.out, "runs", c, name))
            results[(name, c)] = r
            counts[c][r["termination"]] = counts[c].get(r["termination"], 0) + 1
            if r["termination"] == "invalid":
                row.append("invalid")
            else:
                row.append(
                    f"{r['termination']} {r['t']:.0f}s ex={'/'.join(x[:5] for x in r['exits'])} "
                    f"q̇={r['rate']:.2f} f={r['tip_f']:.1f} pen={1e3 * r['link_pen']:.1f}mm"
                )
        print(" | ".join(row), flush=True)
    print()
    for c in configs:
        print(c, json.dumps(dict(sorted(counts[c].items()))))
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump({f"{n}|{c}": r for (n, c), r in results.items()}, f, indent=1)
    inv = {n: r["detail"] for (n, c), r in results.items() if r["termination"] == "invalid"}
    for n, d in sorted(inv.items()):
        print("invalid:", n, d)


if __name__ == "__main__":
    sys.exit(main())
