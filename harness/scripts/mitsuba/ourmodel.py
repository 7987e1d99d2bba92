#!/usr/bin/env python3
"""A Mitsuba 3 integrator restricted to OUR renderer's model of the light transport, to
attribute the bunny anchor's disagreement (README.md): same scene dict as anchor.py, but
the `volpath` integrator replaced by `ourmodel`:

  * the camera ray's first hit enters the medium (eta = 1); a free flight with pdf
    sigma_t e^(-sigma_t t); a flight that reaches the boundary leaves the medium and the
    path ENDS (never re-enters);
  * at each collision, next-event estimation to each point light: the straight segment to
    the light leaves the medium at its first boundary crossing (distance s, attenuation
    e^(-sigma_t s)); from there the light is BLOCKED by any further surface hit
    (`--shadow blocked`, ours) or, with `--shadow transmit`, attenuated by the medium
    along every further crossing (Mitsuba volpath's shadow rays);
  * weights: collision estimator, albedo per collision, isotropic phase 1/(4 pi).

Writes TAG-mi-s{seed}.exr and TAG-mi-runs.jsonl like anchor.py, so compare.py can compare
it with our renderer's runs (copy or link TAG-ours-*).

Usage: ourmodel.py SCENE.toml --spp 64 --runs 4 --tag X [--shadow blocked|transmit]
"""

import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import anchor  # noqa: E402

# Module level: @dr.syntax rewrites `sample`, which then sees globals only.
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(anchor.LLVM19):
    os.environ["DRJIT_LIBLLVM_PATH"] = anchor.LLVM19
import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402
import numpy as np  # noqa: E402

mi.set_variant("llvm_ad_rgb")

# The model's parameters (globals: see above).
P = {}


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tag", required=True)
    ap.add_argument("--shadow", choices=["blocked", "transmit"], default="blocked")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out-dir", default="out/mitsuba")
    args = ap.parse_args()
    dr.set_thread_count(args.threads)
    sc = anchor.load_scene(args.scene)
    mat = sc["material"]
    sigma_t = float(mat["sigma_a"]) + float(mat["sigma_s"])
    albedo = float(mat["sigma_s"]) / sigma_t
    lights = [(mi.Point3f(*map(float, li["position"])), float(li["intensity"]))
              for li in sc["light"]]
    if len(lights) != 1:
        sys.exit("ourmodel.py: one point light only")
    P.update(sigma_t=sigma_t, albedo=albedo, x_l=lights[0][0], inten=lights[0][1],
             transmit=args.shadow == "transmit")

    class OurModel(mi.SamplingIntegrator):
        def __init__(self, props):
            super().__init__(props)

        @dr.syntax
        def sample(self, scene, sampler, ray, medium=None, active=True):
            sigma_t, albedo, x_l, inten = P["sigma_t"], P["albedo"], P["x_l"], P["inten"]
            transmit = P["transmit"]
            si = scene.ray_intersect(mi.Ray3f(ray), active)
            alive = mi.Bool(active) & si.is_valid()
            result = mi.Float(0.0)
            weight = mi.Float(1.0)
            d = mi.Vector3f(ray.d)
            r = si.spawn_ray(d)          # just inside, along the eye ray
            p = mi.Point3f(r.o)
            depth = mi.UInt32(0)
            while alive:
                r = mi.Ray3f(p, d)
                hit = scene.ray_intersect(r, alive)
                t = -dr.log(1.0 - sampler.next_1d(alive)) / sigma_t
                alive &= hit.is_valid() & (t < hit.t)   # a flight past the boundary ends
                p = dr.select(alive, r(t), p)
                # next-event estimation
                to = x_l - p
                dist = dr.norm(to)
                wl = to / dist
                ex = scene.ray_intersect(mi.Ray3f(p, wl), alive)
                ok = alive & ex.is_valid() & (ex.t < dist)
                atten = dr.exp(-sigma_t * ex.t)
                q = ex.p + wl * (1e-4 * (1.0 + dr.max(dr.abs(ex.p))))
                rest = dist - ex.t
                if transmit:
                    # cross every further piece of medium with attenuation
                    inside = mi.Bool(False)
                    go = mi.Bool(ok)
                    while go:
                        h2 = scene.ray_intersect(mi.Ray3f(q, wl, rest), go)
                        go &= h2.is_valid()
                        seg = dr.select(go, h2.t, 0.0)
                        atten = dr.select(go & inside, atten * dr.exp(-sigma_t * seg), atten)
                        inside = dr.select(go, ~inside, inside)
                        q = dr.select(go, h2.p + wl * (1e-4 * (1.0 + dr.max(dr.abs(h2.p)))), q)
                        rest = dr.select(go, rest - seg, rest)
                    ok &= ~inside
                else:
                    ok &= ~scene.ray_test(mi.Ray3f(q, wl, rest), ok)
                contrib = weight * albedo * (inten / (dist * dist)) * atten / (4.0 * math.pi)
                result = dr.select(ok, result + contrib, result)
                weight = dr.select(alive, weight * albedo, weight)
                d = dr.select(alive, mi.warp.square_to_uniform_sphere(sampler.next_2d(alive)), d)
                depth += 1
                alive &= depth < 100000
            return mi.Spectrum(result), mi.Bool(True), []

    mi.register_integrator("ourmodel", lambda props: OurModel(props))
    os.makedirs(args.out_dir, exist_ok=True)
    runs_path = os.path.join(args.out_dir, f"{args.tag}-mi-runs.jsonl")
    open(runs_path, "w").close()
    for k in range(args.runs):
        seed = args.seed + k
        d = anchor.scene_dict(sc, mi, os.getcwd(), seed, args.spp)
        d["integrator"] = {"type": "ourmodel"}
        t0, c0 = time.perf_counter(), time.process_time()
        scene = mi.load_dict(d)
        tl, cl = time.perf_counter() - t0, time.process_time() - c0
        img = np.array(mi.render(scene, spp=args.spp, seed=seed), dtype=np.float32)
        rec = {"scene": args.scene, "seed": seed, "spp": args.spp,
               "seconds": time.perf_counter() - t0, "load_seconds": tl,
               "cpu_seconds": time.process_time() - c0, "load_cpu_seconds": cl,
               "mean": float(img[..., 0].mean()), "variant": "llvm_ad_rgb (ourmodel)",
               "threads": args.threads, "mitsuba": mi.__version__,
               "rr_depth": f"none (ourmodel, shadow {args.shadow})"}
        path = os.path.join(args.out_dir, f"{args.tag}-mi-s{seed}.exr")
        mi.Bitmap(img).write(path)
        rec["exr"] = path
        print(json.dumps(rec), flush=True)
        with open(runs_path, "a") as f:
            f.write(json.dumps(rec) + "\n")


if __name__ == "__main__":
    main()
