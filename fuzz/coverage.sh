#!/usr/bin/env bash
# Line coverage of fuzz targets from their corpora: fuzz/coverage.sh [--run] TARGET...
#
# With --run, first replays each target's corpus under coverage instrumentation
# (`cargo fuzz coverage`); without it, reads the profile an earlier run left in
# fuzz/coverage/<target>/. Prints one tab-separated row per target: the lines of the code
# it hammers (kernel/src/, kernel/capi/src/, harness/src/scene/, harness/src/mesh/ or
# harness/src/shard/) that the corpus executes, of the lines of those files it reaches at
# all, and of all the lines of that code:
#
#     target  covered  of_reached  of_all  files
set -uo pipefail
cd "$(dirname "$0")"
run=0
if [ "${1:-}" = "--run" ]; then run=1; shift; fi
llvm_cov="$(find "$(rustc +nightly --print sysroot)" -name llvm-cov -type f | head -1)"
[ -n "$llvm_cov" ] || { echo "no llvm-cov: rustup component add llvm-tools-preview --toolchain nightly" >&2; exit 1; }

# The source files whose coverage a target's row reports: the code it exists to hammer.
files_of() {
    case "$1" in
        scene_*) echo 'harness/src/scene/' ;;
        mesh_*|bvh_*) echo 'harness/src/mesh/' ;;
        shard_*) echo 'harness/src/shard/' ;;
        capi_*) echo 'kernel/capi/src/' ;;
        *) echo 'kernel/src/' ;;
    esac
}

status=0
for t in "$@"; do
    if [ "$run" -eq 1 ]; then
        cargo +nightly fuzz coverage "$t" "corpus/$t" >"logs/coverage-$t.log" 2>&1 || { status=1; continue; }
    fi
    bin=$(find target -path "*/coverage/*/release/$t" -type f | head -1)
    profile="coverage/$t/coverage.profdata"
    if [ -z "$bin" ] || [ ! -f "$profile" ]; then
        echo "no coverage profile of $t (run with --run)" >&2
        status=1
        continue
    fi
    dir=$(files_of "$t")
    # llvm-cov's columns: file, regions, missed, cover, functions, missed, executed,
    # lines ($8), missed lines ($9), cover, branches, missed, cover.
    "$llvm_cov" report "$bin" -instr-profile="$profile" 2>/dev/null | grep -F "$dir" |
        awk -v t="$t" -v d="$dir" '
            { all += $8; if ($8 > $9) { reached += $8; covered += $8 - $9 } }
            END { printf "%s\t%d\t%d\t%d\t%s\n", t, covered, reached, all, d }'
done
exit "$status"
