#!/usr/bin/env bash
# Runs every fuzz target for a bounded time: fuzz/run.sh [SECONDS_PER_TARGET] (default 20).
#
# Needs a nightly toolchain (cargo-fuzz builds with -Zsanitizer) and cargo-fuzz; installs
# both if they are missing. Seeds each corpus with the committed regressions and the real
# files of `cargo run -p sss-fuzz-bodies --example seed`. A crash fails the run: libFuzzer
# leaves the input in fuzz/artifacts/<target>/; copy it to fuzz/regressions/<target>/ so
# that the stable replay (spec-tests/tests/fuzz_replay.rs for the kernel's targets,
# harness/fuzz-bodies/tests/replay.rs for the others) runs it. Limits as the campaign's
# (fuzz/campaign.sh): 10 s an input, 2 GiB. Prints one summary line per target with its
# executions.
set -uo pipefail
cd "$(dirname "$0")"
seconds="${1:-20}"
# A fixed libFuzzer seed (override with FUZZ_SEED) makes a CI run explore the same inputs
# every time from the committed regressions, so a pass or a crash repeats; fuzz with other
# seeds and longer by hand to explore further.
seed="${FUZZ_SEED:-1}"

if ! rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
    echo "installing the nightly toolchain (cargo-fuzz builds with -Zsanitizer)"
    rustup toolchain install nightly --profile minimal || { echo "fuzzing failed: cannot install nightly"; exit 1; }
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "installing cargo-fuzz"
    cargo install cargo-fuzz --locked || { echo "fuzzing failed: cannot install cargo-fuzz"; exit 1; }
fi

# FUZZ_DEV=1 builds the targets unoptimised (cargo fuzz --dev): the same checks at about
# half the build time, but a scene with the built-in bunny then takes longer than the
# 10 s an input may (a timeout), so CI uses the default optimised build.
profile=()
[ "${FUZZ_DEV:-0}" = 1 ] && profile=(--dev)
targets=$(cargo +nightly fuzz list) || exit 1
cargo +nightly fuzz build "${profile[@]}" || exit 1
mkdir -p corpus logs
(cd .. && cargo run -q -p sss-fuzz-bodies --example seed -- fuzz/corpus >/dev/null) || exit 1
status=0
summary=()
for t in $targets; do
    mkdir -p "corpus/$t"
    # Seed the corpus with the committed regressions (crashes found before).
    if [ -d "regressions/$t" ]; then
        cp -n regressions/"$t"/* "corpus/$t/" 2>/dev/null || true
    fi
    log="logs/$t.log"
    cargo +nightly fuzz run "${profile[@]}" "$t" "corpus/$t" -- -max_total_time="$seconds" -seed="$seed" \
        -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -close_fd_mask=1 -print_final_stats=1 >"$log" 2>&1
    rc=$?
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    if [ "$rc" -eq 0 ]; then
        summary+=("fuzz $t: ${execs:-?} executions in ${seconds} s (${rate:-?}/s, seed $seed), no crash")
    else
        status=1
        summary+=("fuzz $t: CRASH after ${execs:-?} executions, see fuzz/$log and fuzz/artifacts/$t/")
        tail -40 "$log"
    fi
done
printf '%s\n' "${summary[@]}"
exit "$status"
