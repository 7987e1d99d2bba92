#!/usr/bin/env bash
# Merges the partials of a sharded `sss slab` run (see slab-array.sbatch):
#
#   sbatch --dependency=afterok:<array job id> slab-merge.sbatch DIR [sss merge options...]
#
# Writes DIR/merged.json (the unsharded run's --json, bit for bit apart from "seconds",
# which is the sum of the shards') and passes the other options on (--csv FILE,
# --plot FILE). An incomplete set fails with one line naming the missing shards;
# `--allow-partial` merges what there is and says which fraction of the photons it has.
#
#SBATCH --job-name=sss-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

dir="${1:?usage: slab-merge.sbatch DIR [sss merge options...]}"
shift
sss="${SSS:-sss}"

shopt -s nullglob
parts=("$dir"/part-*.sssp)
if [ "${#parts[@]}" -eq 0 ]; then
    echo "error: no partial files $dir/part-*.sssp" >&2
    exit 1
fi
echo "sss merge of ${#parts[@]} partial(s) in $dir on $(hostname -s)"
trap 'rm -f "$dir/merged.json.tmp"' EXIT
"$sss" merge "${parts[@]}" --json "$@" > "$dir/merged.json.tmp"
mv "$dir/merged.json.tmp" "$dir/merged.json"
echo "wrote $dir/merged.json"
