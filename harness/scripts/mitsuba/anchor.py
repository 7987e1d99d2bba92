#!/usr/bin/env python3
"""Render one of our scene TOMLs with Mitsuba 3 (`volpath`) as an independent reference.

Reads a scene file of ours (tomllib), builds the equivalent Mitsuba 3 scene dict and
renders K independent runs (seeds seed0 .. seed0+K-1) at a given spp, recording the wall
time of each; writes one EXR per run and a JSON of the timings to the output directory.

Supported subset of our scene format: a pinhole camera, point lights, a mesh surface
(an OBJ or PLY `path`; a `builtin` mesh needs --mesh FILE with an export of it) with flat
normals, a homogeneous isotropic material (g = 0) with eta = 1 and no gloss.
Anything else is refused, so that the two renderers never silently render different
scenes.

Conventions (verified empirically, see README.md in this directory):
  * Image orientation: Mitsuba's look_at frame puts +x_camera = up x dir, and its
    perspective sensor maps +x_camera to the *left* of the image, so with the same
    origin/target/up the two renderers produce the same (unmirrored) image; checked by
    comparing the bunny's silhouette (see README).
  * fov: our fov_deg is the full horizontal angle -> Mitsuba `fov`, `fov_axis = "x"`.
  * Pixels: both use a box filter over the pixel square, so a pixel value is the average
    radiance over the pixel; Mitsuba's hdrfilm stores radiance.
  * Point light: our `intensity` is radiant intensity (W/sr); so is Mitsuba's `point`
    emitter's `intensity`.
  * Medium: sigma_t = sigma_a + sigma_s, albedo = sigma_s / sigma_t, isotropic phase,
    interior of the mesh, `null` BSDF on the boundary (eta = 1, no surface reflection).

Usage (from the repository root):
  python3 harness/scripts/mitsuba/anchor.py harness/scenes/bunny-anchor-thin.toml \
      --spp 64 --runs 8 --seed 1 --variant llvm_ad_rgb --threads 2 --out-dir out/mitsuba
"""

import argparse
import json
import math
import os
import sys
import time
import tomllib

LLVM19 = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"


def load_scene(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def check_supported(sc):
    cam = sc["camera"]
    if cam.get("kind", "pinhole") != "pinhole":
        sys.exit("anchor.py: only pinhole cameras are supported")
    if sc.get("occluder"):
        sys.exit("anchor.py: occluders are not supported")
    for light in sc["light"]:
        if light.get("kind") != "point":
            sys.exit("anchor.py: only point lights are supported")
    surf = sc["surface"]
    if surf.get("kind") != "mesh":
        sys.exit("anchor.py: only mesh surfaces are supported")
    if surf.get("normals", "flat") != "flat":
        sys.exit("anchor.py: only flat normals are supported")
    mat = sc["material"]
    if float(mat.get("eta", 1.0)) != 1.0:
        sys.exit("anchor.py: only eta = 1 is supported")
    if float(mat.get("g", 0.0)) != 0.0:
        sys.exit("anchor.py: only g = 0 is supported")
    if float(mat.get("ks", 0.0)) != 0.0:
        sys.exit("anchor.py: a Phong gloss is not supported")


def scene_dict(sc, mi, scene_dir, seed, spp, rr_depth=1000, mesh_override=None,
               resolution=None):
    """The Mitsuba 3 scene dict equivalent to our scene `sc`."""
    check_supported(sc)
    cam = sc["camera"]
    surf = sc["surface"]
    mat = sc["material"]
    if resolution is None:
        resolution = cam["resolution"]
    w, h = int(resolution[0]), int(resolution[1])

    integrator = {"type": "volpath", "max_depth": -1}
    if rr_depth is not None:  # None: Mitsuba's default (rr_depth 5)
        integrator["rr_depth"] = int(rr_depth)

    sensor = {
        "type": "perspective",
        "fov": float(cam["fov_deg"]),
        "fov_axis": "x",
        # Same origin/target/up as ours gives the same, unmirrored image (verified).
        "to_world": mi.ScalarTransform4f().look_at(
            origin=[float(v) for v in cam["position"]],
            target=[float(v) for v in cam["look_at"]],
            up=[float(v) for v in cam.get("up", [0, 1, 0])],
        ),
        "sampler": {"type": "independent", "sample_count": int(spp), "seed": int(seed)},
        "film": {
            "type": "hdrfilm",
            "width": w,
            "height": h,
            "pixel_format": "rgb",
            "component_format": "float32",
            "rfilter": {"type": "box"},
        },
    }

    if mesh_override is not None:
        mesh_path = mesh_override
    elif "path" in surf:
        mesh_path = surf["path"]
        if not os.path.isabs(mesh_path) and not os.path.exists(mesh_path):
            mesh_path = os.path.join(scene_dir, mesh_path)
    else:
        sys.exit("anchor.py: builtin meshes need --mesh FILE.obj (an export of the mesh)")
    ext = os.path.splitext(mesh_path)[1].lower()
    mesh_type = {".obj": "obj", ".ply": "ply"}.get(ext)
    if mesh_type is None:
        sys.exit(f"anchor.py: unsupported mesh format {ext}")

    sigma_a = float(mat["sigma_a"])
    sigma_s = float(mat["sigma_s"])
    sigma_t = sigma_a + sigma_s
    medium = {
        "type": "homogeneous",
        "sigma_t": sigma_t,
        "albedo": sigma_s / sigma_t,
        "phase": {"type": "isotropic"},
        "sample_emitters": True,
    }
    shape = {
        "type": mesh_type,
        "filename": os.path.abspath(mesh_path),
        "face_normals": True,
        # Ours: scaled about the origin, then translated.
        "to_world": mi.ScalarTransform4f()
        .translate([float(x) for x in surf.get("translate", [0.0, 0.0, 0.0])])
        .scale(float(surf.get("scale", 1.0))),
        "bsdf": {"type": "null"},
        "interior": medium,
    }

    d = {"type": "scene", "integrator": integrator, "sensor": sensor, "bunny": shape}
    for i, light in enumerate(sc["light"]):
        d[f"light{i}"] = {
            "type": "point",
            "position": [float(v) for v in light["position"]],
            "intensity": {"type": "rgb", "value": [float(light["intensity"])] * 3},
        }
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--runs", type=int, default=1, help="K independent runs")
    ap.add_argument("--seed", type=int, default=1, help="first seed; run k uses seed+k")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rr-depth", default="1000",
                    help="volpath rr_depth (an integer, or 'default' for Mitsuba's 5)")
    ap.add_argument("--pass-spp", type=int, default=0,
                    help="render each run in passes of this many spp (0: one pass); "
                         "bounds the LLVM variant's wavefront memory")
    ap.add_argument("--mesh", default=None, help="mesh file overriding the scene's")
    ap.add_argument("--resolution", type=int, nargs=2, default=None)
    ap.add_argument("--out-dir", default="out/mitsuba")
    ap.add_argument("--tag", default=None, help="file name prefix (default: scene stem)")
    args = ap.parse_args()

    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM19):
        # Debian 12's LLVM 15 cannot compile Dr.Jit 1.5's kernels ("Cannot select:
        # fminimum"); LLVM 19 (apt-get install libllvm19) can.
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM19
    import drjit as dr
    import mitsuba as mi
    import numpy as np

    mi.set_variant(args.variant)
    dr.set_thread_count(args.threads)

    sc = load_scene(args.scene)
    stem = args.tag or os.path.splitext(os.path.basename(args.scene))[0]
    os.makedirs(args.out_dir, exist_ok=True)
    rr = None if args.rr_depth == "default" else int(args.rr_depth)
    records = []
    runs_path = os.path.join(args.out_dir, f"{stem}-mi-runs.jsonl")
    for k in range(args.runs):
        seed = args.seed + k
        pass_spp = args.pass_spp if args.pass_spp > 0 else args.spp
        if args.spp % pass_spp:
            sys.exit("anchor.py: --spp must be a multiple of --pass-spp")
        npass = args.spp // pass_spp
        t0 = time.perf_counter()
        c0 = time.process_time()
        d = scene_dict(sc, mi, os.getcwd(), seed, pass_spp, rr_depth=rr,
                       mesh_override=args.mesh, resolution=args.resolution)
        scene = mi.load_dict(d)
        t_load = time.perf_counter() - t0
        c_load = time.process_time() - c0
        acc = None
        for p in range(npass):
            # Distinct seeds per pass and run: seed * 1_000_003 + p never collides for
            # the small seeds and pass counts used here.
            img = mi.render(scene, spp=pass_spp, seed=seed * 1_000_003 + p)
            arr = np.array(img, dtype=np.float64)
            acc = arr if acc is None else acc + arr
        img = (acc / npass).astype(np.float32)
        seconds = time.perf_counter() - t0
        cpu = time.process_time() - c0
        path = os.path.join(args.out_dir, f"{stem}-mi-s{seed}.exr")
        mi.Bitmap(img).write(path)
        rec = {"scene": args.scene, "seed": seed, "spp": args.spp, "seconds": seconds,
               "load_seconds": t_load,
               "cpu_seconds": cpu, "load_cpu_seconds": c_load, "mean": float(img[..., 0].mean()), "exr": path,
               "variant": args.variant, "threads": args.threads, "mitsuba": mi.__version__,
               "rr_depth": rr if rr is not None else "default (5)",
               "pass_spp": pass_spp, "loadavg": os.getloadavg()[0]}
        records.append(rec)
        print(json.dumps(rec), flush=True)
        # Appended, so that runs interleaved with our renderer's (run-anchor.sh) gather
        # in one file.
        with open(runs_path, "a") as f:
            f.write(json.dumps(rec) + "\n")


if __name__ == "__main__":
    main()
