#!/usr/bin/env python3
"""Compare K independent renders by our pure MC with K independent renders by Mitsuba 3.

Inputs: the EXRs and run records that run-anchor.sh writes into out/mitsuba/ for a TAG
(TAG-ours-s{1..K}.exr with TAG-ours-runs.jsonl; TAG-mi-s{1..K}.exr with TAG-mi-runs.jsonl).
Only channel 0 is used (the scenes are grey: all channels are equal in both renderers).

Definitions
  * Per pixel p, renderer r with K_r runs x_k(p): mean m_r(p), sample variance
    v_r(p) (ddof 1) = the variance of ONE run (one N-spp render), se_r(p) = sqrt(v_r/K_r).
  * Lit pixels: c(p) = (m_ours + m_mi)/2 >= 1 % of the 99th percentile of c over the
    pixels where c > 0 (the same mask for both renderers).
  * (a) Mean lit value of each run (mean over lit pixels), its mean and SE over the K
    runs; the difference of the two renderers in combined SEs.
  * (b) Per lit pixel z = (m_ours - m_mi) / sqrt(se_ours^2 + se_mi^2): fractions with
    |z| > 2, 3, 4 against the Gaussian expectation, and against the null expectation of
    this statistic with K runs each (per-pixel variances estimated from K runs give
    Student-like tails): simulated with Gaussian runs of each pixel's own variances.
    Mean z and chi^2/dof = mean z^2.
  * (c) Relative RMSE of one run: sqrt(mean over lit pixels of v_r(p)) / mean over lit
    pixels of c(p). Time per run: render seconds (ours: the report's `seconds`, scene
    loading excluded; Mitsuba: wall time of load + render minus load). Then the time to
    a relative RMSE e is t_run * (rel_rmse_run / e)^2 (the variance falls as 1/time).

Usage: compare.py TAG [--dir out/mitsuba]  -> TAG-compare.json, TAG-compare.md
"""

import argparse
import glob
import json
import math
import os
import re

import numpy as np


def load_exrs(pattern):
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    files = sorted(glob.glob(pattern), key=lambda f: int(re.search(r"-s(\d+)\.exr$", f).group(1)))
    if not files:
        raise SystemExit(f"compare.py: no files match {pattern}")
    return files, np.stack([np.array(mi.Bitmap(f), dtype=np.float64)[..., 0] for f in files])


def lit_pixels(ma, mb):
    """The combined mean c of two renderers' mean images, the lit mask (c at least 1 % of
    the 99th percentile of c over the pixels where c > 0) and that percentile."""
    c = 0.5 * (ma + mb)
    p99 = np.percentile(c[c > 0], 99)
    return c, c >= 0.01 * p99, p99


def gauss_tail(t):
    return math.erfc(t / math.sqrt(2.0))


def simulated_null(va, vb, ka, kb, reps, rng):
    """Fractions |z| > 2, 3, 4 and mean z^2 of the two-sample statistic under the null,
    with Gaussian runs of each pixel's variances va, vb (K_a, K_b runs)."""
    n = va.size
    tot = np.zeros(3)
    z2 = 0.0
    for _ in range(reps):
        xa = rng.standard_normal((ka, n)) * np.sqrt(va)
        xb = rng.standard_normal((kb, n)) * np.sqrt(vb)
        se = np.sqrt(xa.var(axis=0, ddof=1) / ka + xb.var(axis=0, ddof=1) / kb)
        z = (xa.mean(axis=0) - xb.mean(axis=0)) / np.where(se > 0, se, np.inf)
        az = np.abs(z)
        tot += [np.mean(az > 2), np.mean(az > 3), np.mean(az > 4)]
        z2 += np.mean(z * z)
    return tot / reps, z2 / reps


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tag")
    ap.add_argument("--dir", default="out/mitsuba")
    ap.add_argument("--title", default=None)
    args = ap.parse_args()
    d, tag = args.dir, args.tag

    fa, a = load_exrs(os.path.join(d, f"{tag}-ours-s*.exr"))
    fb, b = load_exrs(os.path.join(d, f"{tag}-mi-s*.exr"))
    ka, kb = len(a), len(b)
    with open(os.path.join(d, f"{tag}-ours-runs.jsonl")) as f:
        ours_runs = [json.loads(line) for line in f if line.strip()]
    with open(os.path.join(d, f"{tag}-mi-runs.jsonl")) as f:
        mi_runs = [json.loads(line) for line in f if line.strip()]
    mi_meta = dict(mi_runs[0])
    mi_meta["runs"] = mi_runs
    t_a = np.array([r["seconds"] for r in ours_runs])
    t_b = np.array([r["seconds"] - r["load_seconds"] for r in mi_meta["runs"]])
    spp_a, spp_b = ours_runs[0]["spp"], mi_meta["spp"]
    # CPU seconds (user + system, all threads; recorded by run-anchor.sh), halved: the
    # wall time of 2 threads on 2 otherwise idle cores, robust to a shared machine's load.
    have_cpu = all("cpu_seconds" in r for r in ours_runs + mi_meta["runs"])
    if have_cpu:
        c_a = np.array([r["cpu_seconds"] for r in ours_runs]) / 2
        c_b = np.array([r["cpu_seconds"] - r["load_cpu_seconds"] for r in mi_meta["runs"]]) / 2

    ma, mb = a.mean(0), b.mean(0)
    va, vb = a.var(0, ddof=1), b.var(0, ddof=1)
    c, lit, p99 = lit_pixels(ma, mb)
    nlit = int(lit.sum())

    # (a) mean lit value
    run_a = a[:, lit].mean(1)
    run_b = b[:, lit].mean(1)
    mean_a, se_a = run_a.mean(), run_a.std(ddof=1) / math.sqrt(ka)
    mean_b, se_b = run_b.mean(), run_b.std(ddof=1) / math.sqrt(kb)
    se_ab = math.hypot(se_a, se_b)
    mean_z = (mean_a - mean_b) / se_ab

    # (b) pixel by pixel
    sea, seb = va[lit] / ka, vb[lit] / kb
    se = np.sqrt(sea + seb)
    ok = se > 0
    z = (ma[lit] - mb[lit])[ok] / se[ok]
    az = np.abs(z)
    frac = {t: float(np.mean(az > t)) for t in (2, 3, 4)}
    gauss = {t: gauss_tail(t) for t in (2, 3, 4)}
    rng = np.random.default_rng(12345)
    null_frac, null_z2 = simulated_null(va[lit][ok], vb[lit][ok], ka, kb, 20, rng)

    # Where: ratio of sums in 32 x 32 blocks, and the mean z per block.
    h, w = c.shape
    bs = 32
    blocks = []
    for r0 in range(0, h, bs):
        row = []
        for c0 in range(0, w, bs):
            sl = (slice(r0, r0 + bs), slice(c0, c0 + bs))
            m = lit[sl]
            if m.sum() < 16:
                row.append(None)
                continue
            sa_, sb_ = ma[sl][m].sum(), mb[sl][m].sum()
            row.append(round(float(sa_ / sb_), 3) if sb_ > 0 else None)
        blocks.append(row)

    # (c) relative RMSE per unit time
    mean_lit = float(c[lit].mean())
    rel_a = math.sqrt(va[lit].mean()) / mean_lit
    rel_b = math.sqrt(vb[lit].mean()) / mean_lit
    tr_a, tr_b = float(t_a.mean()), float(t_b.mean())
    targets = (0.05, 0.02, 0.01)
    tt_a = {e: tr_a * (rel_a / e) ** 2 for e in targets}
    tt_b = {e: tr_b * (rel_b / e) ** 2 for e in targets}
    if have_cpu:
        tc_a, tc_b = float(c_a.mean()), float(c_b.mean())
        ttc_a = {e: tc_a * (rel_a / e) ** 2 for e in targets}
        ttc_b = {e: tc_b * (rel_b / e) ** 2 for e in targets}

    out = {
        "tag": tag,
        "ours": {"runs": ka, "spp": spp_a, "seconds_per_run": tr_a, "seconds": t_a.tolist()},
        "mitsuba": {"runs": kb, "spp": spp_b, "seconds_per_run": tr_b, "seconds": t_b.tolist(),
                    "variant": mi_meta["variant"], "version": mi_meta["mitsuba"],
                    "rr_depth": mi_meta["rr_depth"], "threads": mi_meta["threads"]},
        "lit_pixels": nlit, "lit_threshold": 0.01 * p99,
        "mean_lit": {"ours": mean_a, "ours_se": se_a, "mitsuba": mean_b, "mitsuba_se": se_b,
                     "ratio_ours_over_mitsuba": mean_a / mean_b,
                     "difference_in_combined_se": mean_z},
        "pixels": {"n": int(ok.sum()), "frac_abs_z_gt": frac, "gaussian": gauss,
                   "null_simulated": dict(zip((2, 3, 4), null_frac.tolist())),
                   "mean_z": float(z.mean()), "chi2_per_dof": float(np.mean(z * z)),
                   "chi2_per_dof_null_simulated": float(null_z2)},
        "block_ratio_ours_over_mitsuba_32px": blocks,
        "rel_rmse_one_run": {"ours": rel_a, "mitsuba": rel_b},
        "seconds_to_rel_rmse": {"ours": {str(e): v for e, v in tt_a.items()},
                                "mitsuba": {str(e): v for e, v in tt_b.items()}},
        "mitsuba_over_ours_time_to_equal_error": tt_b[0.01] / tt_a[0.01],
    }
    if have_cpu:
        out["cpu_half_seconds_per_run"] = {"ours": c_a.tolist(), "mitsuba": c_b.tolist()}
        out["cpu_half_seconds_to_rel_rmse"] = {
            "ours": {str(e): v for e, v in ttc_a.items()},
            "mitsuba": {str(e): v for e, v in ttc_b.items()}}
        out["mitsuba_over_ours_cpu_to_equal_error"] = ttc_b[0.01] / ttc_a[0.01]
    with open(os.path.join(d, f"{tag}-compare.json"), "w") as f:
        json.dump(out, f, indent=1)
    # z map for inspection
    import mitsuba as mi
    zmap = np.zeros_like(c, dtype=np.float32)
    zz = np.zeros(nlit)
    zz[ok] = z
    zmap[lit] = zz
    mi.Bitmap(zmap[..., None]).write(os.path.join(d, f"{tag}-z.exr"))

    L = []
    L.append(f"# {args.title or tag}: our pure MC vs Mitsuba {mi_meta['mitsuba']} volpath\n")
    L.append(f"- ours: K = {ka} runs x {spp_a} spp, {tr_a:.2f} s per run (2 threads)")
    L.append(f"- Mitsuba ({mi_meta['variant']}, rr_depth {mi_meta['rr_depth']}): K = {kb} runs x "
             f"{spp_b} spp, {tr_b:.2f} s per run (2 threads, scene load excluded)")
    L.append(f"- lit pixels: {nlit} (combined mean >= {0.01 * p99:.3g})\n")
    L.append("## (a) Mean lit pixel value\n")
    L.append("| renderer | mean | SE |\n|---|---|---|")
    L.append(f"| ours | {mean_a:.6g} | {se_a:.3g} |")
    L.append(f"| Mitsuba | {mean_b:.6g} | {se_b:.3g} |")
    L.append(f"\nours / Mitsuba = {mean_a / mean_b:.4f}; difference = {mean_z:+.2f} combined SE\n")
    L.append("## (b) Pixel by pixel\n")
    L.append("| | \\|z\\|>2 | \\|z\\|>3 | \\|z\\|>4 |\n|---|---|---|---|")
    L.append("| measured | " + " | ".join(f"{frac[t]:.4f}" for t in (2, 3, 4)) + " |")
    L.append("| Gaussian | " + " | ".join(f"{gauss[t]:.5f}" for t in (2, 3, 4)) + " |")
    L.append(f"| null, K = {ka}+{kb} runs (simulated) | " +
             " | ".join(f"{x:.5f}" for x in null_frac) + " |")
    L.append(f"\nmean z = {z.mean():+.3f} (SE {1 / math.sqrt(z.size):.3f} if independent); "
             f"chi^2/dof = {np.mean(z * z):.3f} (null: {null_z2:.3f})\n")
    L.append("Ratio ours / Mitsuba of the summed lit values in 32 x 32 pixel blocks "
             "(row 0 = top of the image; blank: < 16 lit pixels):\n")
    L.append("| " + " | ".join(f"x{j * bs}" for j in range(w // bs)) + " |")
    L.append("|" + "---|" * (w // bs))
    for row in blocks:
        L.append("| " + " | ".join("" if v is None else f"{v:.3f}" for v in row) + " |")
    L.append("\n## (c) Relative RMSE and time to error (this machine, 2 threads)\n")
    L.append("| renderer | rel. RMSE of one run | s per run | to 5 % | to 2 % | to 1 % |")
    L.append("|---|---|---|---|---|---|")
    L.append(f"| ours | {rel_a:.4f} | {tr_a:.2f} | " +
             " | ".join(f"{tt_a[e]:.1f} s" for e in targets) + " |")
    L.append(f"| Mitsuba | {rel_b:.4f} | {tr_b:.2f} | " +
             " | ".join(f"{tt_b[e]:.1f} s" for e in targets) + " |")
    L.append(f"\nMitsuba / ours time to equal error (wall): {tt_b[0.01] / tt_a[0.01]:.2f}\n")
    L.append(f"Wall seconds per run, ours: {', '.join(f'{x:.1f}' for x in t_a)}; "
             f"Mitsuba: {', '.join(f'{x:.1f}' for x in t_b)}\n")
    if have_cpu:
        L.append("By CPU time / 2 (user + system of all threads, halved: 2 threads on 2 idle "
                 "cores; robust to the load of a shared machine):\n")
        L.append("| renderer | CPU/2 s per run | to 5 % | to 2 % | to 1 % |")
        L.append("|---|---|---|---|---|")
        L.append(f"| ours | {tc_a:.2f} | " + " | ".join(f"{ttc_a[e]:.1f} s" for e in targets) + " |")
        L.append(f"| Mitsuba | {tc_b:.2f} | " + " | ".join(f"{ttc_b[e]:.1f} s" for e in targets) + " |")
        L.append(f"\nMitsuba / ours CPU to equal error: {ttc_b[0.01] / ttc_a[0.01]:.2f}\n")
    md = "\n".join(L)
    with open(os.path.join(d, f"{tag}-compare.md"), "w") as f:
        f.write(md)
    print(md)


if __name__ == "__main__":
    main()
