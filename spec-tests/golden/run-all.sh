#!/usr/bin/env bash
# method §8's cross-platform determinism check: the golden workload (sss-golden) must print
# the hash committed in spec-tests/golden/EXPECTED_HASH on
#   - x86_64 Linux, natively (release, and a debug build too);
#   - aarch64 Linux under qemu-user;
#   - a bare-metal Cortex-M4F (thumbv7em-none-eabihf) under qemu-system-arm, mps2-an386;
#   - wasm32-wasip1 under Node's built-in node:wasi.
# It installs what it needs (rustup targets; Debian packages gcc-aarch64-linux-gnu,
# qemu-user, qemu-system-arm), prints a table platform → hash, the firmware's figures
# (flash size, peak stack, panic symbols), and exits 1 on any mismatch, on a platform
# that cannot run, or if the release firmware links any panic machinery.
#
# Usage: spec-tests/golden/run-all.sh [--bless]
#   --bless   after all platforms agree with each other, write their hash to
#             EXPECTED_HASH (for an intended, announced value change).
# Environment:
#   GOLDEN_ALLOW_SKIP=1  a platform whose tools are missing is skipped instead of failing.
#   GOLDEN_OUT=DIR       where each platform's output goes (default: TARGET/golden).
#   CARGO_TARGET_DIR     honoured.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

bless=0
for arg in "$@"; do
    case "$arg" in
        --bless) bless=1 ;;
        -h | --help) sed -n '2,21p' "$0"; exit 0 ;;
        *) echo "run-all.sh: unknown argument: $arg" >&2; exit 2 ;;
    esac
done

step() { printf '\n--> %s\n' "$*"; }
now_ns() { date +%s%N; }

# ---------------------------------------------------------------------------- installs
step "rustup targets"
targets=(aarch64-unknown-linux-gnu thumbv7em-none-eabihf wasm32-wasip1)
if command -v rustup >/dev/null 2>&1; then
    installed="$(rustup target list --installed)"
    missing=()
    for t in "${targets[@]}"; do
        grep -qx "$t" <<<"$installed" || missing+=("$t")
    done
    if ((${#missing[@]})); then
        rustup target add "${missing[@]}"
    else
        echo "installed: ${targets[*]}"
    fi
else
    echo "rustup not found: not installing targets (${targets[*]})"
fi

step "Debian packages"
# libc6-dev-arm64-cross is only a Recommends of gcc-aarch64-linux-gnu, but the link needs
# it (and its libc6-arm64-cross is the sysroot that qemu-aarch64 -L points at).
packages=(gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user qemu-system-arm)
missing=()
for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
    echo "installed: ${packages[*]}"
elif ! command -v apt-get >/dev/null 2>&1; then
    echo "apt-get not available: not installing ${missing[*]}"
else
    sudo=()
    if [ "$(id -u)" != 0 ]; then
        if command -v sudo >/dev/null 2>&1; then sudo=(sudo); else
            echo "not root and no sudo: not installing ${missing[*]}"
            missing=()
        fi
    fi
    if ((${#missing[@]})); then
        echo "installing ${missing[*]}"
        "${sudo[@]}" apt-get update -qq
        DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
            "${missing[@]}" >/dev/null
    fi
fi

# ----------------------------------------------------------------------------- set-up
expected="$(tr -d '[:space:]' <"$here/EXPECTED_HASH")"
if ! [[ "$expected" =~ ^[0-9a-f]{16}$ ]]; then
    echo "EXPECTED_HASH does not hold 16 lowercase hex digits: '$expected'" >&2
    exit 1
fi
target_dir="$(cargo metadata --no-deps --format-version 1 |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
target_dir="${target_dir:-$root/target}"
out="${GOLDEN_OUT:-$target_dir/golden}"
mkdir -p "$out"
rm -f "$out"/*.out "$out"/*.err

names=()
hashes=()
results=()
times=()
failed=0

# record NAME STATUS HASH SECONDS
record() {
    names+=("$1")
    results+=("$2")
    hashes+=("$3")
    times+=("$4")
    case "$2" in
        ok) ;;
        skipped) [ "${GOLDEN_ALLOW_SKIP:-0}" = 1 ] || failed=1 ;;
        *) failed=1 ;;
    esac
}

# run NAME COMMAND...: runs the golden program, keeps its output, records its hash.
run() {
    local name="$1"
    shift
    local file="$out/$name"
    local t0 t1 rc=0
    t0="$(now_ns)"
    "$@" >"$file.out" 2>"$file.err" || rc=$?
    t1="$(now_ns)"
    local seconds
    seconds="$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", (b - a) / 1e9 }')"
    local hash
    hash="$(head -n 1 "$file.out" | tr -d '\r')"
    if [ "$rc" != 0 ]; then
        echo "$name: exit code $rc; stderr:" >&2
        tail -n 20 "$file.err" >&2
        record "$name" "exit $rc" "${hash:-?}" "$seconds"
    elif ! [[ "$hash" =~ ^[0-9a-f]{16}$ ]]; then
        echo "$name: no hash on the first line of its output" >&2
        record "$name" "no hash" "?" "$seconds"
    elif [ "$hash" = "$expected" ]; then
        record "$name" ok "$hash" "$seconds"
    else
        record "$name" MISMATCH "$hash" "$seconds"
    fi
    echo "$name: ${hash:-?} (${seconds} s)"
}

skip() {
    echo "$1: SKIPPED: $2"
    record "$1" skipped "-" "-"
}

# ---------------------------------------------------------------------------- x86_64
step "x86_64-linux: release and debug builds"
cargo build --release -p sss-golden --bin golden
run x86_64-linux-release "$target_dir/release/golden"
cargo build -p sss-golden --bin golden
run x86_64-linux-debug "$target_dir/debug/golden"

# --------------------------------------------------------------------------- aarch64
step "aarch64-linux under qemu-user"
if ! command -v aarch64-linux-gnu-gcc >/dev/null 2>&1; then
    skip aarch64-linux "no aarch64-linux-gnu-gcc (Debian package gcc-aarch64-linux-gnu)"
elif ! command -v qemu-aarch64 >/dev/null 2>&1; then
    skip aarch64-linux "no qemu-aarch64 (Debian package qemu-user)"
else
    CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
        cargo build --release -p sss-golden --bin golden --target aarch64-unknown-linux-gnu
    run aarch64-linux qemu-aarch64 -L /usr/aarch64-linux-gnu \
        "$target_dir/aarch64-unknown-linux-gnu/release/golden"
fi

# ---------------------------------------------------------------------------- Cortex-M
step "thumbv7em-none-eabihf (Cortex-M4F) under qemu-system-arm, mps2-an386"
firmware="$target_dir/thumbv7em-none-eabihf/release/sss-firmware"
qemu_m4=(timeout 120 qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic
    -semihosting-config enable=on,target=native -kernel)
flash_full="-" flash_walk="-" stack_full="-" stack_walk="-" panics="-"
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    skip cortex-m4 "no qemu-system-arm (Debian package qemu-system-arm)"
else
    # The walk-only image first (its ELF is overwritten by the full one below): the
    # hybrid photon walk on the half-space alone, for the flash figure of such a firmware.
    cargo build --release -p sss-firmware --target thumbv7em-none-eabihf --features walk-only
    cp "$firmware" "$out/sss-firmware-walk-only.elf"
    cargo build --release -p sss-firmware --target thumbv7em-none-eabihf
    cp "$firmware" "$out/sss-firmware.elf"
    run cortex-m4 "${qemu_m4[@]}" "$out/sss-firmware.elf"

    # The walk-only image must print the same part line as the full workload.
    rc=0
    "${qemu_m4[@]}" "$out/sss-firmware-walk-only.elf" >"$out/cortex-m4-walk-only.out" \
        2>"$out/cortex-m4-walk-only.err" || rc=$?
    walk_line="$(grep '^part photon-halfspace-paper ' "$out/cortex-m4-walk-only.out" || true)"
    if [ "$rc" != 0 ] || [ -z "$walk_line" ] ||
        ! grep -qxF "$walk_line" "$out/x86_64-linux-release.out"; then
        echo "cortex-m4 walk-only: exit $rc, part line '$walk_line' differs from the host's" >&2
        failed=1
    else
        echo "cortex-m4 walk-only: $walk_line"
    fi

    # Figures: flash = what the image puts in ROM (.vector_table + .text + .rodata + the
    # .data initialisers, i.e. size's text + data); peak stack as painted and scanned.
    sizer="$(command -v size || command -v llvm-size || command -v arm-none-eabi-size || true)"
    if [ -n "$sizer" ]; then
        flash_full="$("$sizer" "$out/sss-firmware.elf" | awk 'NR == 2 { print $1 + $2 }')"
        flash_walk="$("$sizer" "$out/sss-firmware-walk-only.elf" | awk 'NR == 2 { print $1 + $2 }')"
    fi
    stack_full="$(sed -n 's/^peak stack \([0-9]*\) .*/\1/p' "$out/cortex-m4.err")"
    stack_walk="$(sed -n 's/^part photon-halfspace-paper stack [0-9]* own \([0-9]*\) .*/\1/p' \
        "$out/cortex-m4-walk-only.err")"

    # No panic machinery may be linked into the release firmware: no panic handler
    # (rust_begin_unwind) and no core::panicking function means no panic path is reachable.
    nm_tool="$(command -v nm || command -v llvm-nm || command -v arm-none-eabi-nm || true)"
    if [ -z "$nm_tool" ]; then
        echo "no nm: cannot check the firmware for panic symbols" >&2
        failed=1
    else
        for elf in sss-firmware.elf sss-firmware-walk-only.elf; do
            "$nm_tool" -C "$out/$elf" | grep -E 'core::panicking|4core9panicking|rust_begin_unwind' \
                >"$out/$elf.panics" || true
        done
        panics="$(cat "$out/sss-firmware.elf.panics" "$out/sss-firmware-walk-only.elf.panics" | wc -l)"
        if [ "$panics" != 0 ]; then
            echo "the release firmware links panic machinery:" >&2
            cat "$out"/*.panics >&2
            failed=1
        fi
    fi
fi

# --------------------------------------------------------------------------- wasm32
step "wasm32-wasip1 under node:wasi"
if ! command -v node >/dev/null 2>&1; then
    skip wasm32-wasip1 "no node"
else
    cargo build --release -p sss-golden --bin golden --target wasm32-wasip1
    run wasm32-wasip1 node --no-warnings "$here/wasi-run.mjs" \
        "$target_dir/wasm32-wasip1/release/golden.wasm"
fi

# --------------------------------------------------------------------------- summary
step "golden hash (expected $expected)"
printf '%-22s %-16s %-9s %s\n' platform hash result "run [s]"
for i in "${!names[@]}"; do
    printf '%-22s %-16s %-9s %s\n' "${names[$i]}" "${hashes[$i]}" "${results[$i]}" "${times[$i]}"
done
printf '\nfirmware (thumbv7em-none-eabihf, release): flash %s bytes (walk-only %s), ' \
    "$flash_full" "$flash_walk"
printf 'peak stack %s bytes (hybrid walk alone %s), panic symbols %s\n' \
    "$stack_full" "$stack_walk" "$panics"

# Where platforms disagree, show which parts do (each report has one line per part).
reference="$out/x86_64-linux-release.out"
disagree=0
for i in "${!names[@]}"; do
    f="$out/${names[$i]}.out"
    if [ -s "$f" ] && [ -s "$reference" ] && [ "$f" != "$reference" ] &&
        ! cmp -s "$reference" "$f"; then
        disagree=1
        echo "--- lines that differ, x86_64-linux-release (<) vs ${names[$i]} (>):"
        diff "$reference" "$f" || true
    fi
done
if ((!disagree)) && [ -s "$reference" ] && [ "$(head -n 1 "$reference")" != "$expected" ]; then
    echo "every platform that ran agrees on $(head -n 1 "$reference"), but EXPECTED_HASH is" \
        "$expected: the workload's values changed on all platforms alike (if intended, it is a" \
        "value-breaking change: announce it and run run-all.sh --bless)."
fi

if ((bless)); then
    agreed=1
    first=""
    for i in "${!names[@]}"; do
        h="${hashes[$i]}"
        [[ "$h" =~ ^[0-9a-f]{16}$ ]] || { agreed=0; continue; }
        first="${first:-$h}"
        [ "$h" = "$first" ] || agreed=0
    done
    if ((agreed)) && [ -n "$first" ] && ((${#names[@]} == 5)); then
        echo "$first" >"$here/EXPECTED_HASH"
        echo "blessed: EXPECTED_HASH = $first (was $expected)"
        [ "$first" = "$expected" ] || echo "the value changed: announce it in the changelog"
        exit 0
    fi
    echo "not blessed: the platforms do not all agree" >&2
    exit 1
fi

if ((failed)); then
    echo "FAILED: see above (outputs in $out)" >&2
    exit 1
fi
echo "all platforms print $expected"
