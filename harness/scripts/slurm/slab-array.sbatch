#!/usr/bin/env bash
# One shard of a sharded `sss slab` run per Slurm array task.
#
#   sbatch --array=0-$((N-1)) slab-array.sbatch DIR [sss slab options...]
#
# Task I of the array (SLURM_ARRAY_TASK_ID) runs shard I of N (SLURM_ARRAY_TASK_COUNT) and
# writes DIR/part-I.sssp; the array must be 0-(N-1) without a step (submit.sh does this).
# Every task gets the same options, so every partial is of the same run; `sss merge`
# (slab-merge.sbatch, submitted with --dependency=afterok:<array job>) combines them into
# the output of the unsharded run, bit for bit. The sss binary is $SSS (default: `sss` on
# PATH); the threads per task are SLURM_CPUS_PER_TASK (sbatch --cpus-per-task), else 1.
# A task killed part way leaves no DIR/part-I.sssp (only a *.tmp): resubmit that index
# alone (sbatch --array=I ... with SSS_SHARD_COUNT=N, since a one-task array counts 1).
#
#SBATCH --job-name=sss-slab
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

dir="${1:?usage: slab-array.sbatch DIR [sss slab options...]}"
shift
sss="${SSS:-sss}"
index="${SLURM_ARRAY_TASK_ID:?not a Slurm array task (submit with sbatch --array=0-(N-1))}"
# A resubmitted single task (sbatch --array=5) has a task count of 1: SSS_SHARD_COUNT
# gives the run's N then.
count="${SSS_SHARD_COUNT:-${SLURM_ARRAY_TASK_COUNT:?no SLURM_ARRAY_TASK_COUNT}}"
threads="${SLURM_CPUS_PER_TASK:-1}"

mkdir -p "$dir"
echo "sss slab shard $index/$count on $(hostname -s), $threads thread(s): $*"
exec "$sss" slab "$@" --quiet --threads "$threads" \
    --shard "$index/$count" --partial "$dir/part-$index.sssp"
