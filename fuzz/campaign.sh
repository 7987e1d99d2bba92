#!/usr/bin/env bash
# A recorded fuzzing campaign: fuzz/campaign.sh [RUNS] [TARGET...]
#
# Runs each target (all of them by default) for RUNS executions (default 10^7) from its
# corpus (seeded with the committed regressions and the real files of
# `cargo run -p sss-fuzz-bodies --example seed`), one after another on one core, with
# libFuzzer's limits: 10 s per input (a slower input is a timeout), 2 GiB of RSS and of
# a single allocation (beyond, an out-of-memory). Then measures each target's line
# coverage of the code it hammers (fuzz/coverage.sh: `cargo fuzz coverage` over the
# corpus, `llvm-cov report` on that code's files). Appends one tab-separated row per
# target to fuzz/logs/campaign.tsv:
#
#     target  runs  seconds  exec_per_s  peak_rss_mb  corpus  result  lines_covered  of_reached  of_all  files
#
# With MAX_SECONDS set, a target also stops after that many seconds (its row gives the
# executions it reached). A crash, timeout or out-of-memory leaves its input in
# fuzz/artifacts/<target>/ and the run goes on with the next target; the exit status is 1
# if any target failed. Needs the nightly toolchain with llvm-tools-preview (installed
# here if missing).
set -uo pipefail
cd "$(dirname "$0")"
runs="${1:-10000000}"
shift || true
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal || exit 1
rustup component add llvm-tools-preview --toolchain nightly >/dev/null 2>&1 || exit 1
cargo fuzz --version >/dev/null 2>&1 || cargo install cargo-fuzz --locked || exit 1
targets=("$@")
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < <(cargo +nightly fuzz list)
cargo +nightly fuzz build -O || exit 1
mkdir -p corpus logs
(cd .. && cargo run -q -p sss-fuzz-bodies --example seed -- fuzz/corpus) || exit 1
tsv=logs/campaign.tsv
[ -f "$tsv" ] || printf 'target\truns\tseconds\texec_per_s\tpeak_rss_mb\tcorpus\tresult\tlines_covered\tof_reached\tof_all\tfiles\n' >"$tsv"

status=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t"
    [ -d "regressions/$t" ] && cp -n regressions/"$t"/* "corpus/$t/" 2>/dev/null
    log="logs/campaign-$t.log"
    start=$(date +%s)
    cap=()
    [ -n "${MAX_SECONDS:-}" ] && cap=(-max_total_time="$MAX_SECONDS")
    cargo +nightly fuzz run -O "$t" "corpus/$t" -- -runs="$runs" "${cap[@]}" -seed=1 -timeout=10 \
        -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1 -close_fd_mask=1 >"$log" 2>&1
    rc=$?
    seconds=$(( $(date +%s) - start ))
    stat() { grep -o "stat::$1: *[0-9]*" "$log" | grep -o '[0-9]*$' | tail -1; }
    executed=$(stat number_of_executed_units)
    rate=$(stat average_exec_per_sec)
    rss=$(stat peak_rss_mb)
    result=ok
    if [ "$rc" -ne 0 ]; then
        status=1
        if grep -q 'ERROR: libFuzzer: timeout' "$log"; then result=timeout
        elif grep -q 'out-of-memory' "$log"; then result=out-of-memory
        else result=crash; fi
    fi
    # Coverage of the corpus the run left (fuzz/coverage.sh: covered, of the lines of the
    # files reached, of all the lines of the target's code).
    IFS=$'\t' read -r _ covered reached total dir < <(bash coverage.sh --run "$t") || true
    corpus=$(find "corpus/$t" -type f | wc -l)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "${executed:-?}" "$seconds" "${rate:-?}" \
        "${rss:-?}" "$corpus" "$result" "${covered:-?}" "${reached:-?}" "${total:-?}" "${dir:-?}" | tee -a "$tsv"
done
exit "$status"
