#!/bin/bash
# A forcenav sweep spread over a Slurm cluster: a job array with one shard per task, then a
# merge job that starts when every task has succeeded.
#
#   jid=$(sbatch --parsable --array=0-15 examples/slurm/sweep.sbatch SWEEP.toml OUT)
#   sbatch --dependency=afterok:$jid examples/slurm/sweep.sbatch --merge SWEEP.toml OUT
#
# Task I of an array of N writes OUT/shard-I (`forcenav sweep --shard I/N`, the runs whose
# index is I modulo N) on $SLURM_CPUS_PER_TASK threads; the merge job writes OUT/all
# (runs.csv in index order, summary.json, the heat maps) with `forcenav sweep-merge`, which
# refuses shards of another sweep file or another forcenav build. A task that is requeued or
# resubmitted resumes its shard (`--resume`): finished runs are kept.
#
# FORCENAV names the binary (default: `forcenav` on PATH); OUT must be on a file system every
# node sees. Set --cpus-per-task (and --time, --mem, --partition) for your cluster.
#SBATCH --job-name=forcenav-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=forcenav-sweep-%A_%a.out
set -euo pipefail
FORCENAV=${FORCENAV:-forcenav}

if [ "${1:-}" = --merge ]; then
    sweep=${2:?usage: sweep.sbatch --merge SWEEP.toml OUT}
    out=${3:?usage: sweep.sbatch --merge SWEEP.toml OUT}
    shopt -s nullglob
    shards=("$out"/shard-*)
    if [ ${#shards[@]} -eq 0 ]; then
        echo "no shard directories in $out" >&2
        exit 2
    fi
    exec "$FORCENAV" sweep-merge "$out/all" "${shards[@]}"
fi

sweep=${1:?usage: sbatch --array=0-N sweep.sbatch SWEEP.toml OUT}
out=${2:?usage: sbatch --array=0-N sweep.sbatch SWEEP.toml OUT}
i=${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=0-N ...}
n=${SLURM_ARRAY_TASK_COUNT:?submit as a job array: sbatch --array=0-N ...}
mkdir -p "$out"
exec "$FORCENAV" sweep "$sweep" --out "$out/shard-$i" --shard "$i/$n" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --resume
