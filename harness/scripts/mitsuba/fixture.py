#!/usr/bin/env python3
"""Regenerate the CI fixture of harness/tests/mitsuba_anchor.rs: Mitsuba 3's per-pixel
mean and standard error of a small (32 x 32) version of a scene of ours.

K independent Mitsuba volpath runs (seeds 1..K) of SCENE at --resolution W H; per pixel
the mean and the SE of the mean (sample standard deviation over runs / sqrt(K)) of
channel 0, written as JSON with 6 significant digits, row-major, row 0 at the top.

Usage (repository root):
  python3 harness/scripts/mitsuba/fixture.py harness/scenes/ellipsoid-anchor-thin.toml \
      harness/tests/fixtures/mitsuba-anchor-32-thin.json --spp 4096 --runs 16
"""

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import anchor  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("out")
    ap.add_argument("--spp", type=int, default=4096)
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--resolution", type=int, nargs=2, default=[32, 32])
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rr-depth", type=int, default=1000)
    ap.add_argument("--mesh", default=None,
                    help="an OBJ export of a builtin mesh (see export_builtin.py)")
    args = ap.parse_args()

    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(anchor.LLVM19):
        os.environ["DRJIT_LIBLLVM_PATH"] = anchor.LLVM19
    import drjit as dr
    import mitsuba as mi
    import numpy as np

    mi.set_variant(args.variant)
    dr.set_thread_count(args.threads)
    sc = anchor.load_scene(args.scene)
    runs = []
    t0 = time.perf_counter()
    for k in range(args.runs):
        d = anchor.scene_dict(sc, mi, os.getcwd(), k + 1, args.spp, rr_depth=args.rr_depth,
                              mesh_override=args.mesh, resolution=args.resolution)
        scene = mi.load_dict(d)
        img = mi.render(scene, spp=args.spp, seed=k + 1)
        runs.append(np.array(img, dtype=np.float64)[..., 0])
    seconds = time.perf_counter() - t0
    x = np.stack(runs)
    mean = x.mean(0)
    se = x.std(0, ddof=1) / np.sqrt(len(runs))
    w, h = args.resolution

    def g6(a):
        return [float(f"{v:.6g}") for v in a.ravel()]

    out = {
        "about": "Mitsuba 3 volpath per-pixel mean and SE of the mean (channel 0), row-major, "
                 "row 0 at the top; regenerate with harness/scripts/mitsuba/fixture.py",
        "scene": args.scene, "resolution": [w, h], "spp": args.spp, "runs": args.runs,
        "mitsuba": mi.__version__, "variant": args.variant, "rr_depth": args.rr_depth,
        "seconds": round(seconds, 1),
        "command": "python3 harness/scripts/mitsuba/fixture.py " + " ".join(sys.argv[1:]),
        "mean_image": float(mean.mean()),
        "mean": g6(mean), "se": g6(se),
    }
    with open(args.out, "w") as f:
        json.dump(out, f, separators=(",", ":"))
        f.write("\n")
    print(f"{args.out}: mean {mean.mean():.6g}, {seconds:.1f} s, "
          f"{os.path.getsize(args.out)} bytes")


if __name__ == "__main__":
    main()
