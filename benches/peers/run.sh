#!/usr/bin/env bash
# forcenav against its peers, side by side in one go: issue 12's rows
#   fig05-disk-pi whole run vs the pure-Python peer            (goal ≥ 300×)
#   point-mass plant substep vs MuJoCo, per phase               (goal ≥ 10× in every phase)
#   3-link arm plant substep vs MuJoCo's 3-link arm, per phase  (goal ≥ 5×)
# and prints the ratio of the medians per row.
#
# usage: benches/peers/run.sh [--full]
#   --full   also the in-process row: criterion fig05/100s_no_log against the peer's loop
#            over the same 100 s horizon (sim.stop_at_convergence = false; ~1 min more)
# env:     FORCENAV (default target/release/forcenav), PEERS_VENV (default target/peers-venv),
#          PLANT_BENCH, FIG05_BENCH (prebuilt executables of forcenav-sim's criterion benches
#          plant and fig05: skips building them), RUNS (whole-process runs of forcenav, default 11), ROUNDS (rounds of the plant
#          rows, default 3), STEPS (MuJoCo steps per phase and round, default 100000)
#
# Builds nothing heavy: it uses the existing release binary (cargo build --release -p
# forcenav-cli only if it is missing) and compiles the criterion bench `plant` of
# forcenav-sim (release profile, shared with the binary's dependencies). MuJoCo comes from
# the venv (created with `pip install mujoco==4.0.0`, the pin of python/requirements-test.txt,
# when missing). The Python peer needs only python3.
set -euo pipefail
cd "$(dirname "$0")/../.."
FULL=0
[ "${1:-}" = "--full" ] && FULL=1
FORCENAV=${FORCENAV:-target/release/forcenav}
VENV=${PEERS_VENV:-target/peers-venv}
RUNS=${RUNS:-11}
STEPS=${STEPS:-100000}
ROUNDS=${ROUNDS:-3}
OUT=$(mktemp -d "${TMPDIR:-/tmp}/forcenav-peers.XXXXXX")
trap 'rm -rf "$OUT"' EXIT

if [ ! -x "$FORCENAV" ]; then cargo build --release -p forcenav-cli; fi
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q mujoco==4.0.0
fi
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $(python3 --version); mujoco $("$VENV/bin/python" -c 'import mujoco; print(mujoco.__version__)'); forcenav $("$FORCENAV" --version 2>/dev/null || echo '?')"

# --- whole run: forcenav's events first (the peer asserts its own against them)
"$FORCENAV" run fig05-disk-pi --every 1000000000 --out "$OUT/fig05" >/dev/null || true
test -s "$OUT/fig05/events.csv"
whole_process() { # N runs of the whole process, one wall time (s) per line
  for _ in $(seq "$1"); do
    local t0 t1
    t0=$(date +%s%N)
    "$FORCENAV" run fig05-disk-pi --every 1000000000 --out "$OUT/w" >/dev/null || true
    t1=$(date +%s%N)
    echo "$(( t1 - t0 ))e-9"
  done
}
echo "fig05 whole process: $RUNS runs around the peer's 3 ..."
whole_process $(( (RUNS + 1) / 2 )) >"$OUT/whole.txt"
PEER_OK=1
python3 benches/peers/python_peer.py --runs 3 --events "$OUT/fig05/events.csv" --json \
  >"$OUT/peer.json" || PEER_OK=0
whole_process $(( RUNS / 2 )) >>"$OUT/whole.txt"

# --- the plants: criterion (one iteration = one 1 ms period = 10 substeps) and MuJoCo
# ROUNDS short rounds, each forcenav's plant bench then the two MuJoCo peers, so that both
# sides of a row see the same load; a row's figures are medians over the rounds.
# The bench executables are built once (or given: PLANT_BENCH, FIG05_BENCH) and run directly.
bench_exe() { # the executable of forcenav-sim's criterion bench $1
  cargo bench -q -p forcenav-sim --bench "$1" --no-run --message-format=json 2>"$OUT/build.txt" |
    python3 -c 'import json, sys
for m in map(json.loads, sys.stdin):
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] and m.get("executable"):
        print(m["executable"])' "$1"
}
PLANT_BENCH=${PLANT_BENCH:-$(bench_exe plant)}
[ -x "$PLANT_BENCH" ] || { cat "$OUT/build.txt"; echo "cannot build the bench plant" >&2; exit 1; }
for r in $(seq "$ROUNDS"); do
  echo "plants, round $r of $ROUNDS: criterion plant, MuJoCo point, MuJoCo arm ..."
  "$PLANT_BENCH" --bench --warm-up-time 0.5 --measurement-time 1.5 --noplot \
    >"$OUT/plant.txt" 2>&1 || { cat "$OUT/plant.txt"; exit 1; }
  python3 -c '
import json, sys
e = {f"{g}/{p}": json.load(open(f"target/criterion/{g}/{p}/new/estimates.json"))["median"]["point_estimate"] * 1e-9
     for g, ps in (("plant_point", ("free", "pi_box", "pi_contact")), ("plant_arm", ("free", "contact"))) for p in ps}
print(json.dumps(e))' >>"$OUT/crit_rounds.jsonl"
  "$VENV/bin/python" benches/peers/mujoco_point.py --steps "$STEPS" --json >>"$OUT/mj_point.jsonl"
  "$VENV/bin/python" benches/peers/mujoco_arm.py --steps "$STEPS" --json >>"$OUT/mj_arm.jsonl"
done

if [ "$FULL" = 1 ]; then
  echo "in-process 100 s row: criterion fig05/100s_no_log and the peer's 100 s loop ..."
  "$FORCENAV" run fig05-disk-pi --every 1000000000 --set sim.stop_at_convergence=false \
    --out "$OUT/fig05full" >/dev/null || true
  FIG05_BENCH=${FIG05_BENCH:-$(bench_exe fig05)}
  [ -x "$FIG05_BENCH" ] || { cat "$OUT/build.txt"; echo "cannot build the bench fig05" >&2; exit 1; }
  "$FIG05_BENCH" --bench --noplot '^fig05/100s_no_log$' \
    >"$OUT/fig05bench.txt" 2>&1 || { cat "$OUT/fig05bench.txt"; exit 1; }
  python3 benches/peers/python_peer.py --runs 3 --no-stop --events "$OUT/fig05full/events.csv" \
    --json >"$OUT/peer100.json" || PEER_OK=0
fi

OUT="$OUT" FULL="$FULL" python3 - <<'EOF'
import json, os, statistics
out, full = os.environ["OUT"], os.environ["FULL"] == "1"
crit = lambda g, f: json.load(open(f"target/criterion/{g}/{f}/new/estimates.json"))["median"]["point_estimate"] * 1e-9
SUB = 10  # plant substeps per control period in fig05 and fig12 (sim.plant_substeps)
rows = []
whole = [float(l) for l in open(f"{out}/whole.txt")]
peer = json.load(open(f"{out}/peer.json"))
fw = statistics.median(whole)
rows.append(("fig05 to convergence (57.784 s): forcenav whole process `run --every 1000000000` vs the peer's loop",
             fw, peer["median_s"], 300))
if full:
    p100 = json.load(open(f"{out}/peer100.json"))
    rows.append(("fig05 100 s: criterion fig05/100s_no_log vs the peer's loop, --no-stop",
                 crit("fig05", "100s_no_log"), p100["median_s"], 300))
jl = lambda f: [json.loads(l) for l in open(f"{out}/{f}")]
cr, mp, ma = jl("crit_rounds.jsonl"), jl("mj_point.jsonl"), jl("mj_arm.jsonl")
plant_rows = []
for g, mj, goal, phases in (("plant_point", mp, 10, ("free", "pi_box", "pi_contact")),
                               ("plant_arm", ma, 5, ("free", "contact"))):
    for ph in phases:
        f = [c[f"{g}/{ph}"] / SUB for c in cr]
        p = [m[ph]["median_s_per_step"] for m in mj]
        kind = "point-mass" if g == "plant_point" else "3-link arm"
        rows.append((f"{kind} plant substep, {ph}: criterion {g}/{ph} / {SUB} vs MuJoCo mj_step",
                     statistics.median(f), statistics.median(p), goal))
        plant_rows.append((f"{g}/{ph}", f, p))
fmt = lambda s: f"{s * 1e3:.1f} ms" if s >= 1e-3 else (f"{s * 1e6:.2f} µs" if s >= 1e-6 else f"{s * 1e9:.1f} ns")
print(f"\npeer episodes match forcenav's to 1 ms: {peer['match']}  (peer: {peer['episodes']})")
print(f"forcenav whole process, {len(whole)} runs: " + ", ".join(f"{s * 1e3:.0f}" for s in whole) + " ms")
print(f"peer loop, 3 runs: " + ", ".join(f"{s:.2f}" for s in peer["times_s"]) + " s")
for name, f, p in plant_rows:
    print(f"{name}: forcenav " + ", ".join(fmt(x) for x in f) + " | MuJoCo " + ", ".join(fmt(x) for x in p)
          + " | ratios " + ", ".join(f"{b / a:.1f}" for a, b in zip(f, p)))
print("\n| what | forcenav median | peer median | ratio | goal | met? |\n|---|---|---|---|---|---|")
for what, f, p, goal in rows:
    r = p / f
    print(f"| {what} | {fmt(f)} | {fmt(p)} | {r:.1f}× | ≥ {goal}× | {'yes' if r >= goal else 'no'} |")
EOF
if [ "$PEER_OK" != 1 ]; then
  echo "FAIL: the Python peer's episodes differ from this forcenav's by more than 1 ms: the whole-run row does not compare the same run" >&2
  exit 1
fi
