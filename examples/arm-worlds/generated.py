#!/usr/bin/env python3
"""Generated arm worlds (`forcenav world random --mix arm`), run under several configurations.

Writes worlds 0..N-1 of the arm mix with sweep seed SEED into OUT/worlds/, runs each under the
configurations of perturb_fig12.py (`--configs`, default `default-tip,default-torque`: every
new default, with tip-only and with tip + joint-torque sensing), and prints one row per world,
then per configuration the counts per termination split by the generator's reachability
verdict, and every run that did not converge with its cause.

    python3 examples/arm-worlds/generated.py --forcenav target/release/forcenav \
        --out /tmp/arm-gen --n 60 --seed 1
"""
import argparse
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from perturb_fig12 import CONFIGS, run  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--forcenav", default="target/release/forcenav")
    ap.add_argument("--out", default="/tmp/arm-gen")
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--configs", default="default-tip,default-torque")
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "worlds"), exist_ok=True)
    configs = a.configs.split(",")
    counts = {c: {} for c in configs}
    results = {}
    for i in range(a.first, a.first + a.n):
        path = os.path.join(a.out, "worlds", f"g{i:03d}.toml")
        p = subprocess.run(
            [a.forcenav, "world", "random", "--mix", "arm", "--seed", str(a.seed),
             "--index", str(i), "--out", path, "--force"],
            capture_output=True, text=True,
        )
        if p.returncode != 0:
            print(f"g{i:03d} not generated: {(p.stderr or p.stdout).strip()}", flush=True)
            continue
        fam = re.search(r"family (\S+?),", p.stdout)
        fam = fam.group(1) if fam else "?"
        reach = "unreachable" if "goal unreachable" in p.stdout else "reachable"
        name = f"g{i:03d}"
        row = [f"{name} {fam} {reach}"]
        for c in configs:
            r = run(a.forcenav, path, CONFIGS[c], os.path.join(a.out, "runs", c, name))
            r["family"], r["reach"] = fam, reach
            results[f"{name}|{c}"] = r
            key = f"{reach}:{r['termination']}"
            counts[c][key] = counts[c].get(key, 0) + 1
            row.append(
                r["termination"] if r["termination"] == "invalid"
                else f"{r['termination']} {r['t']:.0f}s f={r['tip_f']:.1f} q̇={r['rate']:.2f}"
            )
        print(" | ".join(row), flush=True)
    print()
    for c in configs:
        print(c, json.dumps(dict(sorted(counts[c].items()))))
    for k, r in sorted(results.items()):
        if r["termination"] != "converged":
            print(k, r["family"], r["reach"], r["termination"], "—", r["detail"][:300])
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
