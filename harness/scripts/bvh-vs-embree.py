#!/usr/bin/env python3
"""Embree side by side with our BVH bench: the same kinds of rays
on the same mesh, one thread, rays/s. Embree is never a dependency of the product; this
script only measures it.

    pip install embreex            # Embree 4.4.0 (one thread per batch call)
    harness/scripts/fetch-meshes.sh
    python3 harness/scripts/bvh-vs-embree.py [out/meshes/bunny.obj]
    cargo bench -p sss-harness --bench bvh   # ours, the same query kinds
    # ours, timed as here (best of 7 passes over 65,536 queries):
    cargo build --release -p sss-harness --example bvh_profile
    target/release/examples/bvh_profile all out/meshes/bunny.obj 65536 7

Query kinds, as in harness/benches/bvh.rs: incoherent closest-hit and any-hit rays (origins
uniform in the bounding box, uniform directions), coherent camera rays (pinhole at 2.5
diagonals on +z, 26° field of view, scanline order), and short rays from interior points with
exponential lengths of mean diagonal/100. The rays are drawn with numpy, not with our RNG, so
the sets differ but their distributions do not.

Memory: the growth of the process's resident set (VmRSS) while the mesh's buffers are
handed to Embree and while the first query commits the scene (the BVH), per triangle; ours
is `bvh_profile memory`, the BVH's own heap bytes.
"""
import sys
import time

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh

N = 1 << 16


def load_obj(path):
    v, f = [], []
    for line in open(path):
        if line.startswith("v "):
            v.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            idx = [int(t.split("/")[0]) - 1 for t in line.split()[1:]]
            for k in range(1, len(idx) - 1):
                f.append([idx[0], idx[k], idx[k + 1]])
    return np.array(v, np.float32), np.array(f, np.int32)


def unit_dirs(rng, n):
    z = 1 - 2 * rng.random(n)
    phi = 2 * np.pi * rng.random(n)
    s = np.sqrt(np.maximum(0, 1 - z * z))
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], 1).astype(np.float32)


def rss_bytes():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    return 0


def rate(fn, reps=7):
    best = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return N / best / 1e6


def main(path):
    verts, faces = load_obj(path)
    corners = verts[faces]
    rss0 = rss_bytes()
    t = time.perf_counter()
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, corners)
    rss1 = rss_bytes()
    # The build is lazy: the first query commits the scene.
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
    build = time.perf_counter() - t
    rss2 = rss_bytes()
    lo, hi = verts.min(0), verts.max(0)
    diag = float(np.linalg.norm(hi - lo))
    rng = np.random.default_rng(2005)
    o = (lo + (hi - lo) * rng.random((N, 3))).astype(np.float32)
    d = unit_dirs(rng, N)
    # Interior points: a ray's first hit is an exit (Embree's Ng is (v1 - v0) x (v2 - v0),
    # like ours, so Ng . d > 0).
    pts = []
    while sum(len(p) for p in pts) < N:
        q = (lo + (hi - lo) * rng.random((N, 3))).astype(np.float32)
        e = unit_dirs(rng, N)
        r = scene.run(q, e, output=1)
        ok = (r["geomID"] >= 0) & (np.einsum("ij,ij->i", r["Ng"], e) > 0)
        pts.append(q[ok])
    inside = np.concatenate(pts)[:N]
    sd = unit_dirs(rng, N)
    sl = (rng.exponential(diag / 100, N)).astype(np.float32)
    c = (lo + hi) / 2
    eye = c + np.array([0, 0.2, 2.5], np.float32) * diag
    fwd = (c - eye) / np.linalg.norm(c - eye)
    right = np.cross(fwd, [0, 1, 0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    h = np.tan(np.radians(13))
    side = int(np.sqrt(N))
    i, j = np.meshgrid(np.arange(side), np.arange(side))
    x = ((2 * (i.ravel() + 0.5) / side - 1) * h)[:, None]
    y = ((1 - 2 * (j.ravel() + 0.5) / side) * h)[:, None]
    cd = fwd + right * x + up * y
    cd = (cd / np.linalg.norm(cd, axis=1)[:, None]).astype(np.float32)
    ce = np.tile(eye.astype(np.float32), (len(cd), 1))
    print(f"{path}: {len(faces)} triangles, build {build * 1e3:.1f} ms (lazy, with one ray)")
    print(f"memory: geometry buffers {(rss1 - rss0) / len(faces):.1f} B/triangle, "
          f"BVH (commit) {(rss2 - rss1) / len(faces):.1f} B/triangle (resident-set growth)")
    print(f"closest-hit incoherent  {rate(lambda: scene.run(o, d)):7.2f} M rays/s")
    print(f"any-hit incoherent      {rate(lambda: scene.run(o, d, query='OCCLUDED')):7.2f} M rays/s")
    print(f"closest-hit camera      {rate(lambda: scene.run(ce, cd)):7.2f} M rays/s")
    exits = np.mean(scene.run(inside, sd, dists=sl) >= 0)
    print(f"short rays from inside  {rate(lambda: scene.run(inside, sd, dists=sl)):7.2f} M rays/s"
          f"  ({100 * exits:.1f} % hit)")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/meshes/bunny.obj")
