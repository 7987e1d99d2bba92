#!/usr/bin/env python3
"""Split every triangle of an OBJ mesh into four at its edge midpoints, N times.

The new vertices are shared by the two triangles of each edge, so a closed, consistently
wound mesh stays closed and keeps its winding; the surface does not move (the midpoints
lie on the old flat triangles). Each level multiplies the triangle count by 4: the glmark2
bunny's 69,666 triangles (harness/scripts/fetch-meshes.sh) become 1,114,656 at N = 2,
the large mesh of the BVH and memory benchmarks.

Only `v` and triangular `f` lines are read (`f a/b/c ...` keeps the vertex index);
everything else is dropped. Usage: subdivide-obj.py IN.obj OUT.obj [--levels N]
"""

import argparse
import sys

import numpy as np


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                if len(parts) != 4:
                    sys.exit(f"subdivide-obj.py: {path}:{number}: a face of {len(parts) - 1} "
                             "vertices; expected triangles")
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                faces.append([i - 1 if i > 0 else len(verts) + i for i in idx])
    return np.array(verts, dtype=np.float64), np.array(faces, dtype=np.int64)


def split(verts, faces):
    a, b, c = faces[:, 0], faces[:, 1], faces[:, 2]
    edges = np.concatenate([np.stack([a, b], 1), np.stack([b, c], 1), np.stack([c, a], 1)])
    key = np.sort(edges, axis=1)
    unique, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    mids = 0.5 * (verts[unique[:, 0]] + verts[unique[:, 1]])
    n, m = len(verts), len(faces)
    ab, bc, ca = (n + inverse[:m], n + inverse[m:2 * m], n + inverse[2 * m:])
    new_faces = np.concatenate([np.stack([a, ab, ca], 1), np.stack([ab, b, bc], 1),
                                np.stack([ca, bc, c], 1), np.stack([ab, bc, ca], 1)])
    return np.concatenate([verts, mids]), new_faces


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--levels", type=int, default=2)
    args = ap.parse_args()
    if args.levels < 0:
        sys.exit(f"subdivide-obj.py: --levels {args.levels}: expected 0 or more")
    verts, faces = read_obj(args.input)
    for _ in range(args.levels):
        verts, faces = split(verts, faces)
    with open(args.output, "w") as f:
        f.write(f"# {args.input} split {args.levels} times at edge midpoints\n")
        np.savetxt(f, verts, fmt="v %.9g %.9g %.9g")
        np.savetxt(f, faces + 1, fmt="f %d %d %d")
    print(f"{args.output}: {len(verts)} vertices, {len(faces)} triangles")


if __name__ == "__main__":
    main()
