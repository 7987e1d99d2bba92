#!/usr/bin/env bash
# The C firmware of sss-capi on a Cortex-M4F: the staticlib built for thumbv7em-none-eabihf,
# a C main (main.c, startup.c, link.ld here; examples/c for the parts it drives through the
# C API) built with Debian's arm-none-eabi-gcc and newlib, run under qemu-system-arm
# (mps2-an386, semihosting for the output, as spec-tests/firmware). It must print the
# golden hash of spec-tests/golden/EXPECTED_HASH.
#
# Two images: `golden` (the library with the `golden` feature; the parts not driven from C
# run in the library) and `c-api-only` (no `golden` feature; the C parts alone, whose part
# lines must equal the golden image's). Prints flash (size's text + data), static RAM
# (data + bss) and the painted peak stack of both, and exits 1 on a wrong hash, a
# mismatch, a failed call into the C API, a run that fails, or panic machinery linked into
# an image. Installs what it needs (the rustup target; Debian packages gcc-arm-none-eabi,
# libnewlib-arm-none-eabi, qemu-system-arm).
#
# Usage: kernel/capi/examples/firmware/run.sh
# Environment: CARGO_TARGET_DIR honoured; outputs in TARGET/capi-firmware.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
capi="$(cd "$here/../.." && pwd)"
root="$(cd "$capi/../.." && pwd)"
cd "$root"

step() { printf '\n--> %s\n' "$*"; }

step "rustup target and Debian packages"
if command -v rustup >/dev/null 2>&1; then
    rustup target add thumbv7em-none-eabihf >/dev/null
fi
packages=(gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)
missing=()
for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if ((${#missing[@]})); then
    sudo=()
    if [ "$(id -u)" != 0 ]; then sudo=(sudo); fi
    echo "installing ${missing[*]}"
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
        "${missing[@]}" >/dev/null
else
    echo "installed: ${packages[*]}"
fi

target_dir="$(cargo metadata --no-deps --format-version 1 |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')"
target_dir="${target_dir:-$root/target}"
out="$target_dir/capi-firmware"
mkdir -p "$out"
lib="$target_dir/thumbv7em-none-eabihf/release/libsss_capi.a"

cflags=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
    -std=c11 -O2 -ffp-contract=off -ffunction-sections -fdata-sections
    -Wall -Wextra -Werror
    -I "$capi/include" -I "$capi/examples/c" -I "$here")
ldflags=(-T "$here/link.ld" -nostartfiles --specs=nano.specs --specs=rdimon.specs
    -Wl,--gc-sections -Wl,--no-warn-execstack -lm)
sources=("$here/main.c" "$here/startup.c" "$capi/examples/c/golden_parts.c"
    "$capi/examples/c/planes.c")
qemu=(timeout 300 qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic
    -semihosting-config enable=on,target=native -kernel)

# build NAME [CARGO FEATURE ARGS...] -- [CFLAGS...]: the staticlib, then the image.
build() {
    local name="$1"
    shift
    local features=()
    while [ "$1" != -- ]; do
        features+=("$1")
        shift
    done
    shift
    cargo rustc -q -p sss-capi --release --target thumbv7em-none-eabihf "${features[@]}" \
        --crate-type staticlib
    cp "$lib" "$out/libsss_capi-$name.a"
    arm-none-eabi-gcc "${cflags[@]}" "$@" "${sources[@]}" "$out/libsss_capi-$name.a" \
        "${ldflags[@]}" -o "$out/$name.elf"
}

step "staticlib for thumbv7em-none-eabihf and the images"
build golden --features golden -- -DSSS_GOLDEN
build c-api-only --
echo "built $out/golden.elf and $out/c-api-only.elf"

failed=0
expected="$(tr -d '[:space:]' <"$root/spec-tests/golden/EXPECTED_HASH")"

# run NAME: runs the image, keeping its stdout and stderr.
run() {
    local rc=0 t0 t1
    t0="$(date +%s%N)"
    "${qemu[@]}" "$out/$1.elf" >"$out/$1.out" 2>"$out/$1.err" || rc=$?
    t1="$(date +%s%N)"
    awk -v a="$t0" -v b="$t1" -v n="$1" -v rc="$rc" \
        'BEGIN { printf "%s: exit %d, %.2f s\n", n, rc, (b - a) / 1e9 }'
    if [ "$rc" != 0 ]; then
        echo "$1: the run failed; stderr:" >&2
        tail -n 20 "$out/$1.err" >&2
        failed=1
    fi
}

step "under qemu-system-arm, mps2-an386"
run golden
run c-api-only
hash="$(head -n 1 "$out/golden.out" | tr -d '\r')"
if [ "$hash" = "$expected" ]; then
    echo "golden: $hash (EXPECTED_HASH)"
else
    echo "golden: the C firmware prints '$hash', EXPECTED_HASH is $expected" >&2
    failed=1
fi
# The C parts' lines of the C-API-only image are the golden image's own.
while read -r line; do
    grep -qxF "$line" "$out/golden.out" || {
        echo "c-api-only: '$line' is not in the golden report" >&2
        failed=1
    }
done < <(grep '^part ' "$out/c-api-only.out")
for name in golden c-api-only; do
    grep -q 'C API failures 0$' "$out/$name.err" || {
        echo "$name: calls into the C API failed:" >&2
        grep 'C API failures' "$out/$name.err" >&2 || true
        failed=1
    }
done

step "figures"
printf '%-12s %12s %14s %12s %s\n' image "flash [B]" "static RAM [B]" "stack [B]" "panic symbols"
for name in golden c-api-only; do
    read -r text data bss _ < <(arm-none-eabi-size "$out/$name.elf" | awk 'NR == 2')
    stack="$(sed -n 's/^peak stack \([0-9]*\) .*/\1/p' "$out/$name.err")"
    panics="$(arm-none-eabi-nm -C "$out/$name.elf" |
        grep -cE 'core::panicking|4core9panicking|rust_begin_unwind' || true)"
    printf '%-12s %12d %14d %12s %s\n' "$name" $((text + data)) $((data + bss)) \
        "${stack:-?}" "$panics"
    if [ "$panics" != 0 ]; then
        echo "$name: panic machinery is linked in" >&2
        failed=1
    fi
done
echo
grep '^part ' "$out/golden.err" | sed 's/^/  /'

if ((failed)); then
    echo "FAILED (outputs in $out)" >&2
    exit 1
fi
echo "the C firmware prints $expected"
