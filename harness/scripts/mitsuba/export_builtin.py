#!/usr/bin/env python3
"""Export the built-in bunny asset (harness/assets/bunny.off, outward-wound) as an OBJ for
Mitsuba, which reads no OFF: `python3 harness/scripts/mitsuba/export_builtin.py OUT.obj`."""
import sys

lines = [l for l in open("harness/assets/bunny.off").read().split("\n")
         if l.strip() and not l.startswith("#")]
assert lines[0].strip() == "OFF"
nv, nf = map(int, lines[1].split()[:2])
with open(sys.argv[1], "w") as f:
    for l in lines[2:2 + nv]:
        f.write("v " + " ".join(l.split()[:3]) + "\n")
    for l in lines[2 + nv:2 + nv + nf]:
        a, b, c = (int(x) + 1 for x in l.split()[1:4])
        f.write(f"f {a} {b} {c}\n")
