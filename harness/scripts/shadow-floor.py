#!/usr/bin/env python3
"""Noise per sample against the shadow-roulette floor (BENCHMARKS.md, "Shadow-ray roulette
floor").

For each floor, K pure-MC renders of SCENE with seeds 1..K (2 threads), then the relative
RMSE of one render: sqrt(mean over lit pixels of the per-pixel variance across the seeds)
over the mean lit value. Reads the EXRs with Mitsuba's Bitmap (`pip install mitsuba`).
Run from the repository root after `cargo build --release -p sss-harness`:

    python3 harness/scripts/shadow-floor.py SCENE.toml K SPP FLOOR [FLOOR ...]

The render times it prints are wall clock (noisy on a shared machine); count instructions
with callgrind for the cost side.
"""
import os
import re
import subprocess
import sys

import numpy as np
import mitsuba as mi


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    scene, k, spp = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    floors = sys.argv[4:]
    mi.set_variant("scalar_rgb")
    os.makedirs("out/shadow-floor", exist_ok=True)
    for floor in floors:
        times, images = [], []
        for seed in range(1, k + 1):
            exr = f"out/shadow-floor/floor-{floor}-s{seed}.exr"
            run = subprocess.run(
                ["target/release/sss", "render", scene, "--method", "mc", "--spp", spp,
                 "--seed", str(seed), "--threads", "2", "--shadow-roulette", floor,
                 "--quiet", "--out", exr],
                capture_output=True, text=True, check=True)
            times.append(float(re.search(r"seed \d+, ([0-9.]+) s", run.stdout + run.stderr).group(1)))
            images.append(np.array(mi.Bitmap(exr))[..., 0])
        stack = np.stack(images)
        mean = stack.mean(0)
        lit = mean > 1e-3 * mean.max()
        rel = np.sqrt(stack.var(0, ddof=1)[lit].mean()) / mean[lit].mean()
        print(f"floor {floor}: {np.mean(times):.3f} s per render, rel. RMSE {rel:.4f}, "
              f"mean lit {mean[lit].mean():.5f}")


if __name__ == "__main__":
    main()
