#!/usr/bin/env python3
"""Write a convex control mesh: an icosphere (subdivided icosahedron, vertices pushed to
the unit sphere) stretched to an ellipsoid. On a convex medium no light path leaves the
medium and enters it again, and no light ray crosses the medium twice, so our renderer's
model (a path that leaves the medium ends; the medium blocks light rays that would cross
it again) and Mitsuba's full light transport coincide exactly.

Usage: ellipsoid.py OUT.obj [--subdiv 3] [--axes 3.2 2.8 2.4]
"""

import argparse

import numpy as np


def icosphere(subdiv):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(subdiv):
        cache = {}

        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in cache:
                m = verts[i] + verts[j]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        nf = []
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return np.array(verts), f


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--subdiv", type=int, default=3)
    ap.add_argument("--axes", type=float, nargs=3, default=[3.2, 2.8, 2.4])
    args = ap.parse_args()
    v, f = icosphere(args.subdiv)
    v = v * np.array(args.axes)
    with open(args.out, "w") as fh:
        fh.write(f"# ellipsoid.py --subdiv {args.subdiv} --axes {' '.join(map(str, args.axes))}: "
                 f"{len(v)} vertices, {len(f)} triangles, convex, outward winding\n")
        for p in v:
            fh.write(f"v {p[0]:.6f} {p[1]:.6f} {p[2]:.6f}\n")
        for a, b, c in f:
            fh.write(f"f {a + 1} {b + 1} {c + 1}\n")


if __name__ == "__main__":
    main()
