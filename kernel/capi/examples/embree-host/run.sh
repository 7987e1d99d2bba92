#!/usr/bin/env bash
# Installs the Debian packages the Embree host needs (if missing), builds
# out/embree-host/sss-embree-render with CMake (which builds the C ABI's staticlib with
# cargo), and runs its agreement test against `sss render` on the built-in bunny at
# 64 x 64 and its thread-count test (harness/tests/embree_host.rs).
#
# Usage: kernel/capi/examples/embree-host/run.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../../.." && pwd)"
cd "$root"

step() { printf '\n--> %s\n' "$*"; }

step "Debian packages"
packages=(cmake g++ libembree-dev libtomlplusplus-dev libtinyobjloader-dev)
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

step "cmake: out/embree-host/sss-embree-render"
cmake -S kernel/capi/examples/embree-host -B out/embree-host -DCMAKE_BUILD_TYPE=Release \
    -DSSS_CARGO_TARGET_DIR="$target_dir" >/dev/null
cmake --build out/embree-host

step "sss-embree-render against sss render: the built-in bunny, 64 x 64; its thread count"
SSS_EMBREE_RENDER="$root/out/embree-host/sss-embree-render" \
    cargo test --release -p sss-harness --test embree_host -- --ignored --nocapture \
    --skip on_a_scene_from_the_environment
