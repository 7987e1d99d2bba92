#!/usr/bin/env python3
"""Side by side on one core: MCML 1.2.2 (Wang & Jacques) against `sss bench --only walk`
on the E1 rows of `sss bench` (half-space, normal incidence, eta = 1), alternated round by round.

Setup (this script installs and downloads nothing; MCML is never part of the product):

    # MCML 1.2.2's C sources (mcml.h, mcmlgo.c, mcmlio.c, mcmlmain.c, mcmlnr.c), e.g. the
    # mcR5pc/ directory of github.com/lhvwang/MCML. The PC copies are named *.C in upper
    # case, which gcc compiles as C++: link them to lower-case names first
    #   for f in *.C *.H; do ln -s "$f" "$(echo "$f" | tr A-Z a-z)"; done
    gcc -O2 -o mcml mcml*.c -lm              # unmodified; gcc 12 warns only that
                                             # ShowVersion is declared implicitly
    cargo build --release -p sss-harness     # ours: target/release/sss

Run:

    python3 harness/scripts/bench-vs-mcml.py --mcml PATH/mcml [--rounds 3] [--seconds 6]

What runs:
* MCML on one layer of thickness 1e8 cm (semi-infinite for these media), n = 1 above,
  inside and below (no specular term, no Fresnel), mu_a = 1/(1 + k), mu_s = k/(1 + k)
  (sigma_t = 1/cm), its own implicit capture and roulette (weight 1e-4, survival 0.1), a
  10 x 10 x 1 grid of 0.1 cm (its absorption tally costs a few operations per step
  whatever the grid). Its photon count per row is sized from a short calibration run to
  take about --seconds. Its rate is photons per CPU second of the child process
  (getrusage), and also per wall second.
* Ours: `sss bench --only walk --json --seconds S`, the kernel's default walk (implicit
  capture, roulette at 1e-4 with survival 0.1), the mc rows, one thread; its CPU time is
  the thread's.
* Rounds: MCML's five rows, then ours, then the next round. These machines are shared and
  the rate of one program varies by tens of per cent between minutes, and only ever
  downwards, so the table gives each program's best round (its rate when nothing else
  interfered) and the ratio of the two bests, beside the median of the per-round ratios.
  Short rows and many rounds (the defaults: 1 s, 9 rounds) suit that better than a few
  long ones.
* Total diffuse reflectance: MCML's RAT line, ours with its standard error, and the exact
  value 1 - H(1) sqrt(1 - alpha) for g = 0 (printed by `sss bench`). MCML reports no
  standard error; it has about the same variance per photon as ours (the same estimator),
  so its error is ours scaled by sqrt(our photons / its photons).
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

from sss_bench_json import loadavg, sss_mc_rows

ROWS = [(10.0, 0.0), (100.0, 0.0), (100.0, 0.5), (100.0, 0.9), (1000.0, 0.0)]


def mci_text(ratio, g, photons, output):
    mua, mus = 1.0 / (1.0 + ratio), ratio / (1.0 + ratio)
    return "\n".join(
        [
            "1.0\t# file version",
            "1\t# number of runs",
            f"{output}\tA\t# output file, ASCII",
            f"{photons}\t# photons",
            "0.1\t0.1\t# dz, dr [cm]",
            "10\t10\t1\t# nz, nr, na",
            "1\t# layers",
            "1.0\t# n above",
            f"1.0\t{mua:.12g}\t{mus:.12g}\t{g:g}\t1.0E+8\t# n mua mus g d",
            "1.0\t# n below",
            "",
        ]
    )


def mcml_run(binary, workdir, ratio, g, photons):
    name = f"k{ratio:g}_g{g:g}"
    mci = os.path.join(workdir, name + ".mci")
    mco = os.path.join(workdir, name + ".mco")
    with open(mci, "w") as f:
        f.write(mci_text(ratio, g, photons, mco))
    if os.path.exists(mco):
        os.remove(mco)
    before = os.times()
    wall = time.perf_counter()
    done = subprocess.run([binary, mci], cwd=workdir, capture_output=True, text=True)
    wall = time.perf_counter() - wall
    after = os.times()
    if done.returncode != 0:
        sys.exit(f"{binary} {mci} failed ({done.returncode}): {done.stdout[-500:]}")
    cpu = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    with open(mco) as f:
        text = f.read()
    m = re.search(r"^\s*([0-9.eE+-]+)\s*#Diffuse reflectance", text, re.MULTILINE)
    if m is None:
        sys.exit(f"no '#Diffuse reflectance' line in {mco}")
    return {"photons": photons, "wall": wall, "cpu": cpu, "rd_total": float(m.group(1))}




def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_sss = os.path.join(here, "..", "..", "target", "release", "sss")
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mcml", required=True, help="the MCML 1.2.2 binary (see the docstring)")
    ap.add_argument("--sss", default=default_sss, help="the release sss binary")
    ap.add_argument("--rounds", type=int, default=9, help="alternated rounds")
    ap.add_argument("--seconds", type=float, default=1.0, help="seconds per row and program")
    args = ap.parse_args()
    if args.rounds < 1:
        sys.exit(f"--rounds must be at least 1, got {args.rounds}")
    if not args.seconds > 0:
        sys.exit(f"--seconds must be positive, got {args.seconds}")
    for path, what in [(args.mcml, "MCML binary"), (args.sss, "sss binary")]:
        if not os.access(path, os.X_OK):
            sys.exit(f"no executable {what} at {path}")

    load_before = loadavg()
    workdir = tempfile.mkdtemp(prefix="mcml-")
    sizes = {}
    for ratio, g in ROWS:
        probe = mcml_run(args.mcml, workdir, ratio, g, 20000)
        rate = probe["photons"] / max(probe["cpu"], 1e-3)
        sizes[(ratio, g)] = max(20000, int(rate * args.seconds))
    rounds = []
    for r in range(args.rounds):
        print(f"round {r + 1}/{args.rounds}: MCML ...", file=sys.stderr)
        theirs = {row: mcml_run(args.mcml, workdir, *row, sizes[row]) for row in ROWS}
        print(f"round {r + 1}/{args.rounds}: sss ...", file=sys.stderr)
        ours, _ = sss_mc_rows(args.sss, args.seconds)
        rounds.append((theirs, ours))
    load_after = loadavg()

    print(f"MCML against sss bench, one thread each, E1 (eta = 1), {args.rounds} rounds")
    print(f"load average before {load_before}, after {load_after}; {os.cpu_count()} cores\n")
    print(
        "| σs/σa | g | MCML best photons/CPU s | sss best photons/CPU s | ratio of bests "
        "| median ratio (CPU) | median ratio (wall) | MCML R | sss R ± SE | exact |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in ROWS:
        ratio, g = row
        mc_rate = [t[row]["photons"] / t[row]["cpu"] for t, _ in rounds]
        our_rate = [o[row]["photons_per_cpu_s"] for _, o in rounds]
        cpu_ratio = [a / b for a, b in zip(our_rate, mc_rate)]
        wall_ratio = [
            o[row]["photons_per_s"] / (t[row]["photons"] / t[row]["wall"]) for t, o in rounds
        ]
        last_t, last_o = rounds[-1][0][row], rounds[-1][1][row]
        exact = last_o.get("exact")
        se_mcml = last_o["rd_total_stderr"] * (last_o["photons"] / last_t["photons"]) ** 0.5
        mcml_r = f"{last_t['rd_total']:.5f}"
        if exact is not None and g == 0.0:
            mcml_r += f" ({(last_t['rd_total'] - exact) / se_mcml:+.1f} σ)"
        print(
            f"| {ratio:g} | {g:g} | {max(mc_rate):,.0f} | {max(our_rate):,.0f} "
            f"| **{max(our_rate) / max(mc_rate):.2f}** | {statistics.median(cpu_ratio):.2f} "
            f"| {statistics.median(wall_ratio):.2f} | {mcml_r} "
            f"| {last_o['rd_total']:.5f} ± {last_o['rd_total_stderr']:.5f} "
            f"| {'—' if exact is None or g != 0.0 else f'{exact:.5f}'} |"
        )


if __name__ == "__main__":
    main()
