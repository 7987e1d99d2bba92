#!/usr/bin/env python3
"""Side by side on one core: MMC (Fang's mesh-based Monte Carlo, through `pmmc`) against
`sss bench --only walk` on the E1 rows of `sss bench` (half-space, normal incidence, eta = 1).

Setup (this script installs nothing; run these yourself):

    apt-get install -y pocl-opencl-icd      # needed even for pmmc's CPU ('sse') path:
                                            # pmmc lists OpenCL devices before any run
    pip install pmmc==0.3.12 numpy
    cargo build --release -p sss-harness    # ours: target/release/sss

Run:

    python3 harness/scripts/bench-vs-mmc.py [--seconds 4] [--batches 8] [--sss PATH]

What runs (the MMC configuration):
* pmmc with compute='sse' (its CPU code, not OpenCL), method='elem', mcmethod=1
  (albedo weighting: implicit capture, as MCML), MCML's roulette (minenergy=1e-4,
  roulettesize=10: survival 0.1), OMP_NUM_THREADS=1 (set here before pmmc loads; on
  2 threads its reflectance reads low: unsynchronised tallies), isreflect=0, on a
  200 x 200 x 100 mean-free-path box (sigma_t = 1/mm, box in mm) split into 6
  tetrahedra (the Kuhn split of the cube along one diagonal), a pencil beam at
  (100.5, 100.3, 0) along +z, medium n = 1 inside and out. The box is semi-infinite for
  these media: the diffusion length 1/sigma_tr is at most 2 mfp at sigma_s/sigma_a = 10,
  so what leaves through the sides or the bottom (100 mfp away) is far below the errors.
  The time gate is set to 10 us (3e6 mfp of path): pmmc's default 5 ns gate would end
  long paths and bias R low at sigma_s/sigma_a = 1000.
* Total reflectance of pmmc: the sum of its `dref` output (issaveref=1), the diffuse
  reflectance per surface triangle as a fraction of the launched weight (its sum plus
  the absorbed energy of outputtype='energy' is 1 to roulette noise: checked at
  sigma_s/sigma_a = 10 and 1000, 0.99992 and 0.99999998). Its standard error comes from
  `--batches` independent runs (seeds 1001, 1002, ...): std(batch means)/sqrt(batches).
  pmmc does not report scattering events, so only photons/s compares.
* Ours: `sss bench --only walk --json --seconds S` (one thread, the kernel's default
  walk: implicit capture, roulette at 1e-4 with survival 0.1), rows mc; its standard
  error is from per-photon contributions.
* Exact: 1 - H(1) sqrt(1 - alpha) (Chandrasekhar's H for isotropic scattering) for g = 0;
  `sss bench` prints it, this script reuses that number. No exact value for g > 0: there
  each estimate is compared with an independent reference if `--reference N` asks for
  one (else the two with each other, combined standard error): N photons of a plain
  double-precision numpy Monte Carlo written here ([`reference`]: the same estimator,
  implicit capture with roulette at 1e-4 and survival 0.1, Henyey-Greenstein by the
  textbook inverse CDF, MCML's direction update; checked at g = 0 against the exact
  value), and its deviation is in the combined standard error of the two.

Rates are wall clock (time.perf_counter around each pmmc.run; our rows' own timers) and
CPU time (time.process_time for pmmc, the thread's CPU time for ours), both on one thread.
On a shared machine the CPU-time ratio is the steadier one; the script prints the load
averages before and after. pmmc's per-call setup (mesh preparation, OpenCL device
listing) is inside its time; a warm-up call runs first, untimed, and the setup is a few
milliseconds against seconds of photons.
"""

import argparse
import contextlib
import io
import math
import os
import sys
import time

from sss_bench_json import loadavg, sss_mc_rows

# pmmc's OpenMP reads this when the library loads.
os.environ["OMP_NUM_THREADS"] = "1"

# sigma_s/sigma_a and g, in `sss bench`'s order.
ROWS = [(10.0, 0.0), (100.0, 0.0), (1000.0, 0.0), (100.0, 0.5), (100.0, 0.9)]
BOX = (200.0, 200.0, 100.0)
SOURCE = [100.5, 100.3, 0.0]  # off the diagonal edges of the split
GATE = 1e-5  # seconds


def box_mesh(np):
    """The box as 8 nodes and 6 tetrahedra (1-based), all sharing the diagonal 0-7."""
    lx, ly, lz = BOX
    node = np.array(
        [[x, y, z] for z in (0.0, lz) for y in (0.0, ly) for x in (0.0, lx)], dtype=float
    )
    elem = []
    # Corner index = x + 2y + 4z; a path 0 -> 7 adding one axis at a time.
    for steps in [(1, 2, 4), (1, 4, 2), (2, 1, 4), (2, 4, 1), (4, 1, 2), (4, 2, 1)]:
        corner, tet = 0, [0]
        for s in steps:
            corner += s
            tet.append(corner)
        elem.append([c + 1 for c in tet])
    return node, np.array(elem, dtype=np.int32)


def pmmc_run(pmmc, np, node, elem, ratio, g, photons, seed):
    mua, mus = 1.0 / (1.0 + ratio), ratio / (1.0 + ratio)
    cfg = {
        "nphoton": int(photons),
        "node": node,
        "elem": elem,
        "elemprop": np.ones(elem.shape[0], dtype=np.int32),
        "tstart": 0.0,
        "tend": GATE,
        "tstep": GATE,
        "srcpos": SOURCE,
        "srcdir": [0.0, 0.0, 1.0],
        "prop": np.array([[0.0, 0.0, 1.0, 1.0], [mua, mus, g, 1.0]]),
        "compute": "sse",
        "method": "elem",
        "mcmethod": 1,
        "minenergy": 1e-4,
        "roulettesize": 10,
        "isreflect": 0,
        "issaveref": 1,
        "seed": int(seed),
        "flog": os.devnull,
    }
    # pmmc echoes every option on stdout.
    with contextlib.redirect_stdout(io.StringIO()):
        wall, cpu = time.perf_counter(), time.process_time()
        out = pmmc.run(cfg)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return float(np.sum(out["dref"])), wall, cpu


def pmmc_row(pmmc, np, node, elem, ratio, g, seconds, batches):
    # Pilot: the rate, to size the batches to about `seconds` in all.
    _, wall, _ = pmmc_run(pmmc, np, node, elem, ratio, g, 2000, 999)
    per_batch = max(2000, int(2000 / max(wall, 1e-6) * seconds / batches))
    rs, walls, cpus = [], 0.0, 0.0
    for b in range(batches):
        r, w, c = pmmc_run(pmmc, np, node, elem, ratio, g, per_batch, 1001 + b)
        rs.append(r)
        walls += w
        cpus += c
    n = per_batch * batches
    mean = sum(rs) / batches
    var = sum((r - mean) ** 2 for r in rs) / (batches - 1)
    return {
        "photons": n,
        "photons_per_s": n / walls,
        "photons_per_cpu_s": n / cpus if cpus > 0 else None,
        "rd_total": mean,
        "rd_total_stderr": math.sqrt(var / batches),
    }


def reference(np, ratio, g, photons, seed):
    """Total diffuse reflectance of the half-space, pencil beam at normal incidence,
    eta = 1, by a vectorised f64 Monte Carlo independent of both programs."""
    albedo = ratio / (1.0 + ratio)
    rng = np.random.default_rng(seed)
    z, w = np.zeros(photons), np.ones(photons)
    ux, uy, uz = np.zeros(photons), np.zeros(photons), np.ones(photons)
    reflected = np.zeros(photons)
    live = np.arange(photons)
    while live.size:
        # Depth z > 0 inside; a free flight of -ln(1 - xi) mean free paths.
        zn = z[live] - uz[live] * np.log1p(-rng.random(live.size))
        out = zn < 0.0
        reflected[live[out]] += w[live[out]]
        live, zn = live[~out], zn[~out]
        z[live] = zn
        w[live] *= albedo
        n = live.size
        xi = rng.random(n)
        if g == 0.0:
            ct = 2.0 * xi - 1.0
        else:
            t = (1.0 - g * g) / (1.0 - g + 2.0 * g * xi)
            ct = (1.0 + g * g - t * t) / (2.0 * g)
        ct = np.clip(ct, -1.0, 1.0)
        st = np.sqrt(1.0 - ct * ct)
        phi = 2.0 * np.pi * rng.random(n)
        cp, sp = np.cos(phi), np.sin(phi)
        a, b, c = ux[live], uy[live], uz[live]
        den = np.sqrt(np.maximum(1.0 - c * c, 0.0))
        polar = den < 1e-5
        safe = np.where(polar, 1.0, den)
        ux[live] = np.where(polar, st * cp, st * (a * c * cp - b * sp) / safe + a * ct)
        uy[live] = np.where(polar, st * sp, st * (b * c * cp + a * sp) / safe + b * ct)
        uz[live] = np.where(polar, np.sign(c) * ct, -st * cp * den + c * ct)
        low = w[live] < 1e-4
        if low.any():
            lo = live[low]
            survive = rng.random(lo.size) < 0.1
            w[lo[survive]] *= 10.0
            w[lo[~survive]] = 0.0
            live = live[w[live] > 0.0]
    return reflected.mean(), reflected.std(ddof=1) / np.sqrt(photons)


def fmt_rate(x):
    return "—" if x is None else f"{x:,.0f}"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_sss = os.path.join(here, "..", "..", "target", "release", "sss")
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=4.0, help="seconds per row and program")
    ap.add_argument("--batches", type=int, default=8, help="pmmc runs per row (for its SE)")
    ap.add_argument("--sss", default=default_sss, help="the release sss binary")
    ap.add_argument(
        "--reference",
        type=int,
        default=0,
        metavar="N",
        help="also run N photons of the independent numpy reference for the g > 0 rows",
    )
    args = ap.parse_args()
    if args.batches < 2:
        sys.exit("--batches must be at least 2 (the standard error needs two)")
    if not os.path.exists(args.sss):
        sys.exit(f"no {args.sss}: run `cargo build --release -p sss-harness` first")
    try:
        import numpy as np
        with contextlib.redirect_stdout(io.StringIO()):
            import pmmc
    except ImportError as e:
        sys.exit(
            f"cannot import pmmc ({e}): apt-get install -y pocl-opencl-icd && "
            "pip install pmmc==0.3.12 numpy"
        )
    version = getattr(pmmc, "__version__", "?")
    if version != "0.3.12":
        print(f"warning: pmmc {version}, the recorded numbers are for 0.3.12", file=sys.stderr)

    load_before = loadavg()
    ours, report = sss_mc_rows(args.sss, args.seconds)
    node, elem = box_mesh(np)
    pmmc_run(pmmc, np, node, elem, 100.0, 0.0, 100, 1)  # warm-up, untimed
    theirs = {}
    for ratio, g in ROWS:
        print(f"pmmc sigma_s/sigma_a = {ratio:g}, g = {g:g} ...", file=sys.stderr)
        theirs[(ratio, g)] = pmmc_row(pmmc, np, node, elem, ratio, g, args.seconds, args.batches)
    load_after = loadavg()
    refs = {}
    if args.reference > 0:
        for ratio, g in ROWS:
            if g != 0.0:
                print(f"reference sigma_s/sigma_a = {ratio:g}, g = {g:g} ...", file=sys.stderr)
                refs[(ratio, g)] = reference(np, ratio, g, args.reference, 7)

    print(f"pmmc {version} against sss bench, one thread each, E1 (eta = 1)")
    print(f"load average before {load_before}, after {load_after}; {os.cpu_count()} cores\n")
    print(
        "| σs/σa | g | pmmc photons/s | sss photons/s | ratio | ratio (CPU time) "
        "| pmmc R ± SE | (R − exact)/SE | sss R ± SE | (R − exact)/SE |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for ratio, g in ROWS:
        o, t = ours[(ratio, g)], theirs[(ratio, g)]
        cpu = (
            o["photons_per_cpu_s"] / t["photons_per_cpu_s"]
            if o.get("photons_per_cpu_s") and t["photons_per_cpu_s"]
            else None
        )
        exact = o["exact"]
        if exact is not None:
            z_t = f"{(t['rd_total'] - exact) / t['rd_total_stderr']:+.1f}"
            z_o = f"{(o['rd_total'] - exact) / o['rd_total_stderr']:+.1f}"
        elif (ratio, g) in refs:
            ref, ref_se = refs[(ratio, g)]
            z_t = f"{(t['rd_total'] - ref) / math.hypot(t['rd_total_stderr'], ref_se):+.1f} vs ref"
            z_o = f"{(o['rd_total'] - ref) / math.hypot(o['rd_total_stderr'], ref_se):+.1f} vs ref"
        else:
            se = math.hypot(t["rd_total_stderr"], o["rd_total_stderr"])
            z_t = "—"
            z_o = f"{(o['rd_total'] - t['rd_total']) / se:+.1f} vs pmmc"
        print(
            f"| {ratio:g} | {g:g} | {fmt_rate(t['photons_per_s'])} | {fmt_rate(o['photons_per_s'])} "
            f"| {o['photons_per_s'] / t['photons_per_s']:.2f}× "
            f"| {'—' if cpu is None else f'{cpu:.2f}×'} "
            f"| {t['rd_total']:.5f} ± {t['rd_total_stderr']:.5f} | {z_t} "
            f"| {o['rd_total']:.5f} ± {o['rd_total_stderr']:.5f} | {z_o} |"
        )
    print(
        "\nexact (g = 0): "
        + ", ".join(f"{r['ratio']:g}: {r['exact']:.5f}" for r in ours.values() if r["exact"])
    )
    for (ratio, g), (ref, se) in refs.items():
        print(
            f"reference (numpy f64, {args.reference} photons) at {ratio:g}, g = {g:g}: "
            f"{ref:.5f} ± {se:.5f}"
        )


if __name__ == "__main__":
    main()
