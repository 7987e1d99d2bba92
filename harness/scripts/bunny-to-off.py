#!/usr/bin/env python3
"""Convert the npm package `bunny` 1.0.1 (the Stanford bunny, public domain) into
harness/assets/bunny.off, the harness's built-in mesh.

    cd "$(mktemp -d)" && npm pack bunny@1.0.1 && tar xzf bunny-1.0.1.tgz
    python3 harness/scripts/bunny-to-off.py package/index.js harness/assets/bunny.off

The package's index.js is `exports.positions=[[x,y,z],...];exports.cells=[[i,j,k],...]`
(0-based triangles). The coordinates are copied verbatim (as written, 6 decimals), so the
conversion is lossless. The script checks what the harness's validation checks: every edge
shared by exactly two triangles traversing it in opposite directions (closed, manifold,
consistently oriented), no repeated index, and positive signed volume (outward normals);
it flips the winding if the volume is negative (it is not, for 1.0.1) and says so. No hole
filling is needed: this decimated bunny (1,839 vertices, 3,674 triangles) is already closed,
unlike the original Stanford scan.
"""
import json
import re
import sys
from collections import Counter


def main(src, dst):
    text = open(src).read()
    parts = {}
    for name in ("positions", "cells"):
        m = re.search(r"exports\." + name + r"\s*=\s*(\[.*?\]\])", text, re.S)
        if not m:
            sys.exit(f"{src}: no exports.{name}")
        # Keep the numbers' text: parse into strings via json with parse_float=str.
        parts[name] = json.loads(m.group(1), parse_float=str, parse_int=str)
    positions = parts["positions"]
    cells = [[int(i) for i in c] for c in parts["cells"]]
    n = len(positions)
    assert all(len(p) == 3 for p in positions), "positions must be 3-vectors"
    assert all(len(c) == 3 for c in cells), "cells must be triangles"
    assert all(0 <= i < n for c in cells for i in c), "index out of range"
    assert all(len(set(c)) == 3 for c in cells), "repeated index"

    directed = Counter()
    for a, b, c in cells:
        for e in ((a, b), (b, c), (c, a)):
            directed[e] += 1
    undirected = Counter()
    for (a, b), k in directed.items():
        undirected[(min(a, b), max(a, b))] += k
    assert all(k == 2 for k in undirected.values()), "not closed and manifold"
    assert all(k == 1 for k in directed.values()), "inconsistent orientation"

    p = [[float(x) for x in q] for q in positions]
    vol = 0.0
    for a, b, c in cells:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = p[a], p[b], p[c]
        vol += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
    vol /= 6.0
    if vol < 0:
        print(f"signed volume {vol}: flipping the winding to point normals out")
        cells = [[a, c, b] for a, b, c in cells]
    used = len({i for c in cells for i in c})
    euler = used - len(undirected) + len(cells)

    with open(dst, "w", newline="\n") as f:
        f.write("OFF\n")
        f.write("# The Stanford bunny from the npm package `bunny` 1.0.1 (Mikola Lysenko;\n")
        f.write("# licence: Public Domain per its package.json; the scan is from the Stanford\n")
        f.write("# 3D Scanning Repository). Converted by harness/scripts/bunny-to-off.py.\n")
        f.write(f"# Closed, manifold, outward; Euler characteristic {euler}; volume {abs(vol):.6f}.\n")
        f.write(f"{n} {len(cells)} {len(undirected)}\n")
        for q in positions:
            f.write(" ".join(q) + "\n")
        for a, b, c in cells:
            f.write(f"3 {a} {b} {c}\n")
    print(f"{dst}: {n} vertices, {len(cells)} triangles, {len(undirected)} edges, "
          f"Euler {euler}, signed volume {vol:.6f}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
