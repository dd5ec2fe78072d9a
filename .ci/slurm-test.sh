#!/usr/bin/env bash
# The Slurm test of issue 12: a one-node Slurm cluster on localhost runs
# examples/slurm/sweep.sbatch as a 4-task job array on a small sweep, then the merge job
# (--dependency=afterok); the merged runs.csv must equal the unsharded run's apart from
# wall_s, and summary.json must be byte-identical.
#
# Needs root and apt (Debian/Ubuntu): installs slurmctld, slurmd, slurm-client and munge when
# missing. Works without systemd or cgroups (proctrack/linuxproc, task/none). The whole test
# runs under a 5-minute timeout that fails it; the daemons it starts are stopped at the end
# (a trap, on failure too), and their logs are printed when it fails.
#
#   .ci/slurm-test.sh            # FORCENAV=path/to/forcenav to use a built binary
set -euo pipefail

if [ -z "${FORCENAV_SLURM_TEST_INNER:-}" ]; then
    export FORCENAV_SLURM_TEST_INNER=1
    exec timeout --kill-after=10 300 "$0" "$@"
fi

repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/forcenav-slurm.XXXXXX)
chmod 755 "$work"
started_munged=0
ok=0

say() { echo "slurm-test: $*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

cleanup() {
    set +e
    if [ "$ok" != 1 ]; then
        say "FAILED; daemon logs and job outputs follow"
        for f in "$work"/slurmctld.log "$work"/slurmd.log "$work"/munged.log "$work"/job/*.out; do
            [ -f "$f" ] && { echo "===== $f"; tail -n 80 "$f"; }
        done
    fi
    if [ -n "${SLURM_CONF:-}" ] && command -v scancel >/dev/null; then
        scancel --quiet --user=root 2>/dev/null
    fi
    for pidfile in "$work"/slurmd.pid "$work"/slurmctld.pid; do
        if [ -f "$pidfile" ]; then
            pid=$(cat "$pidfile")
            kill "$pid" 2>/dev/null
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            kill -9 "$pid" 2>/dev/null
        fi
    done
    if [ "$started_munged" = 1 ] && [ -f "$work/munged.pid" ]; then
        kill "$(cat "$work/munged.pid")" 2>/dev/null
    fi
    rm -rf "$work"
}
trap cleanup EXIT
trap 'say "interrupted or timed out"; exit 1' INT TERM

if [ "$(id -u)" != 0 ]; then
    say "needs root (it installs packages and starts munged, slurmctld and slurmd)"
    exit 1
fi

# 1. The packages.
t0=$(now)
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurmctld slurmd slurm-client munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi
say "packages ready in $(since "$t0") s"

# 2. The forcenav binary.
FORCENAV=${FORCENAV:-}
if [ -z "$FORCENAV" ]; then
    (cd "$repo" && cargo build --release -q -p forcenav-cli)
    FORCENAV="$repo/target/release/forcenav"
fi
FORCENAV=$(realpath "$FORCENAV")
export FORCENAV

# 3. munge: the host name must resolve before munged starts; /run/munge must exist;
#    munged runs as the munge user.
host=$(hostname -s)
if ! getent hosts "$host" >/dev/null; then
    echo "127.0.0.1 $host" >> /etc/hosts
fi
mkdir -p /run/munge /var/lib/munge /var/log/munge /etc/munge
chown munge:munge /run/munge /var/lib/munge /var/log/munge
chmod 755 /run/munge
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    touch "$work/munged.log" "$work/munged.pid"
    chown munge:munge "$work/munged.log" "$work/munged.pid"
    runuser -u munge -- munged --pid-file="$work/munged.pid" --log-file="$work/munged.log"
    started_munged=1
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
fi
munge -n | unmunge >/dev/null

# 4. A one-node cluster on localhost.
mkdir -p "$work/state" "$work/spool" "$work/job"
cpus=$(nproc)
cat > "$work/slurm.conf" <<CONF
ClusterName=forcenav-ci
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdSpoolDir=$work/spool
StateSaveLocation=$work/state
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
t0=$(now)
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 300); do
    state=$(sinfo -h -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.1
done
[ "$state" = idle ] || { say "the node did not become idle (state: '$state')"; exit 1; }
say "cluster up (node idle) in $(since "$t0") s"

# 5. A small sweep: 3 × 3 points of fig05 for 2 s, 9 runs over 4 shards.
cat > "$work/job/small.toml" <<TOML
base = "fig05-disk-pi"
[set]
"sim.horizon" = 2.0
[grid]
"controller.k_i" = [0.01, 0.02, 0.04]
"controller.k_f" = [0.05, 0.08, 0.1]
TOML
"$FORCENAV" sweep "$work/job/small.toml" --out "$work/reference" --threads 2 >/dev/null

cd "$work/job"
t0=$(now)
jid=$(sbatch --parsable --array=0-3 --export=ALL "$repo/examples/slurm/sweep.sbatch" small.toml out)
mid=$(sbatch --parsable --dependency=afterok:"$jid" --export=ALL \
    --output=forcenav-merge-%j.out "$repo/examples/slurm/sweep.sbatch" --merge small.toml out)
say "submitted array job $jid and merge job $mid"
for _ in $(seq 1200); do
    left=$(squeue -h -j "$jid,$mid" 2>/dev/null | wc -l)
    [ "$left" = 0 ] && break
    sleep 0.2
done
[ "$left" = 0 ] || { say "jobs still queued or running"; squeue; exit 1; }
say "array and merge finished in $(since "$t0") s"
for i in 0 1 2 3; do
    [ -f "out/shard-$i/runs.csv" ] || { say "shard $i wrote no runs.csv"; exit 1; }
done
[ -f out/all/summary.json ] || { say "the merge job wrote no summary.json"; exit 1; }

# 6. Equal to the unsharded run, apart from wall_s (the last column).
strip() { sed 's/,[^,]*$//' "$1"; }
if ! diff <(strip "$work/reference/runs.csv") <(strip out/all/runs.csv); then
    say "merged runs.csv differs from the unsharded run"
    exit 1
fi
cmp "$work/reference/summary.json" out/all/summary.json
rows=$(($(wc -l < out/all/runs.csv) - 1))
say "PASS: $rows runs over 4 shards merged equal to the unsharded sweep (runs.csv apart from wall_s, summary.json byte for byte)"
ok=1
