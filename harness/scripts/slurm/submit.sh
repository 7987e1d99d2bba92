#!/usr/bin/env bash
# Submits a sharded `sss slab` run to Slurm: an N-task job array (slab-array.sbatch) and
# a merge job that starts when every task has succeeded (slab-merge.sbatch,
# --dependency=afterok).
#
#   harness/scripts/slurm/submit.sh [-n N] [-d DIR] [-s SSS] [-c CPUS] [-- sss slab options...]
#
#   -n N     shards (array tasks), default 4
#   -d DIR   directory for the partials, logs and merged.json (shared by the nodes),
#            default ./sss-run
#   -s SSS   the sss binary as the nodes see it, default: `command -v sss`
#   -c CPUS  CPUs (threads) per task, default 1
#
# Other sbatch settings come from the environment as usual (SBATCH_PARTITION,
# SBATCH_ACCOUNT, SBATCH_TIMELIMIT, ...). Prints the two job ids on the last line:
# `array=<id> merge=<id>`.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
n=4
dir="./sss-run"
sss="$(command -v sss || true)"
cpus=1
while getopts "n:d:s:c:" opt; do
    case "$opt" in
        n) n="$OPTARG" ;;
        d) dir="$OPTARG" ;;
        s) sss="$OPTARG" ;;
        c) cpus="$OPTARG" ;;
        *) sed -n '2,17p' "$0" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
if ! [[ "$n" =~ ^[1-9][0-9]*$ ]]; then
    echo "error: invalid N = $n: expected an integer >= 1" >&2
    exit 2
fi
if [ -z "$sss" ] || [ ! -x "$sss" ]; then
    echo "error: no sss binary (give -s PATH)" >&2
    exit 2
fi
mkdir -p "$dir/logs"
dir="$(cd "$dir" && pwd)"
sss="$(cd "$(dirname "$sss")" && pwd)/$(basename "$sss")"

# sbatch copies the script to the node, so everything it needs travels in the
# environment (SSS) and the arguments (DIR, the options).
array="$(SSS="$sss" sbatch --parsable --array="0-$((n - 1))" --cpus-per-task="$cpus" \
    --chdir="$dir" --output="$dir/logs/slab-%A_%a.out" --export=ALL \
    "$here/slab-array.sbatch" "$dir" "$@")"
array="${array%%;*}"
merge="$(SSS="$sss" sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --chdir="$dir" --output="$dir/logs/merge-%j.out" --export=ALL \
    "$here/slab-merge.sbatch" "$dir")"
merge="${merge%%;*}"
echo "submitted $n shards as array job $array and the merge as job $merge; result: $dir/merged.json"
echo "array=$array merge=$merge"
