#!/usr/bin/env bash
# Whole-process A/B timing of two forcenav binaries on one scenario, side by side: N runs of
# each, alternated in one loop (so both see the same machine), medians and ranges, and a check
# that both wrote the same trajectory.csv (a speed change must not change outputs).
#
#   benches/ab-whole-process.sh OLD_BIN NEW_BIN [N=11] [SCENARIO=fig05-disk-pi]
#
# Each run is `forcenav run SCENARIO --every 1000000000 --out DIR` (one logged row: the time is
# the simulation's, not the CSV writer's).
set -euo pipefail
old=$1 new=$2 n=${3:-11} scenario=${4:-fig05-disk-pi}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for _ in $(seq 1 "$n"); do
  for which in old new; do
    bin=$old; [ "$which" = new ] && bin=$new
    s=$(date +%s%N)
    "$bin" run "$scenario" --every 1000000000 --out "$dir/$which" >/dev/null 2>&1 || [ $? -eq 1 ]
    e=$(date +%s%N)
    echo "$which $(( (e - s) / 1000 ))" >>"$dir/times"
  done
done
python3 - "$dir/times" <<'PY'
import statistics, sys
t = {}
for line in open(sys.argv[1]):
    k, us = line.split()
    t.setdefault(k, []).append(int(us) / 1000)
for k in ("old", "new"):
    print(f"{k}: median {statistics.median(t[k]):.1f} ms, range {min(t[k]):.1f}-{max(t[k]):.1f} ms ({len(t[k])} runs)")
print(f"ratio old/new: {statistics.median(t['old']) / statistics.median(t['new']):.2f}")
PY
if cmp -s "$dir/old/trajectory.csv" "$dir/new/trajectory.csv"; then
  echo "trajectory.csv identical"
else
  echo "trajectory.csv DIFFERS"; exit 1
fi
