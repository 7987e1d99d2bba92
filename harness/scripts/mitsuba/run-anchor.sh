#!/usr/bin/env bash
# K independent renders of one scene by our pure MC (seeds 1..K) and by Mitsuba 3's volpath
# (seeds 1..K) on the same machine, interleaved (ours seed s, then Mitsuba seed s) so that
# the load of a shared machine falls on both alike, into out/mitsuba/TAG-*. Each run's
# wall time and CPU time (user + system, all threads) are recorded.
# METHODS (default "mc") lists our methods to render for each seed, in this order, before
# Mitsuba's run: pure MC writes TAG-ours-*, any other method M writes TAG-M-* (for
# equal-error.py, which scores them all against the unbiased pair).
# Usage (repository root): [METHODS="mc hybrid"] run-anchor.sh SCENE.toml TAG SPP_OURS SPP_MITSUBA K [anchor.py args...]
set -euo pipefail
scene=$1 tag=$2 spp_ours=$3 spp_mi=$4 k=$5
shift 5
out=out/mitsuba
mkdir -p "$out"
: "${SSS:=./target/release/sss}"
: "${METHODS:=mc}"
# The file name of a method's runs: pure MC keeps the name compare.py reads.
name() { if [ "$1" = mc ]; then echo ours; else echo "$1"; fi; }
for m in $METHODS; do : > "$out/$tag-$(name "$m")-runs.jsonl"; done
: > "$out/$tag-mi-runs.jsonl"
for s in $(seq 1 "$k"); do
  for m in $METHODS; do
    n=$(name "$m")
    json=$(/usr/bin/time -f '%U %S' -o "$out/.cpu" "$SSS" render "$scene" --method "$m" \
      --spp "$spp_ours" --seed "$s" --threads 2 --out "$out/$tag-$n-s$s.exr" --json --quiet)
    cpu=$(awk '{print $1 + $2}' "$out/.cpu")
    load=$(cut -d' ' -f1 /proc/loadavg)
    # The report's JSON with the process's CPU seconds and the load average added.
    echo "${json%\}},\"cpu_seconds\":$cpu,\"loadavg\":$load}" | tee -a "$out/$tag-$n-runs.jsonl"
  done
  python3 harness/scripts/mitsuba/anchor.py "$scene" --spp "$spp_mi" --runs 1 --seed "$s" \
    --threads 2 --out-dir "$out" --tag "$tag" "$@"
done
rm -f "$out/.cpu"
