#!/usr/bin/env python3
"""Time to equal error, bias included: our methods and Mitsuba 3's volpath side by side.

Inputs: the runs that `METHODS="mc hybrid ..." run-anchor.sh SCENE TAG ...` writes into
out/mitsuba/ (TAG-ours-s{1..K}.exr for our pure MC, TAG-M-s{1..K}.exr for each other method
M, TAG-mi-s{1..K}.exr for Mitsuba, each with its runs.jsonl). Channel 0 only (grey scenes).

Definitions (per renderer r with K_r runs x_k(p) of one N-spp render each)
  * m_r(p), v_r(p): the mean and the variance (ddof 1) of one run over the K_r runs.
  * The lit pixels and their mean value M are those of compare.py, from the mean of the
    two unbiased renderers (our MC and Mitsuba, which agree within their standard errors).
  * The reference of r: the mean of the unbiased renderers other than r (our MC and
    Mitsuba averaged for a method of ours; Mitsuba for our MC; our MC for Mitsuba).
  * Runs are paired by seed: d_k(p) = x_k(p) - ref_k(p) for run k. Our methods share
    their random numbers with our MC at equal seeds (a hybrid path is the MC path until
    it switches), so the noise of the difference is measured from the pairs, not added
    up from each renderer's own variance. Every renderer needs the same K.
  * The relative squared bias of r, the noise removed:
        B_r^2 = [mean_p dbar(p)^2 - mean_p s^2(p)] / M^2   (floored at 0)
    with dbar the mean of d_k over the runs and s^2 = var_k(d_k)/K its variance; and its
    resolution, the standard deviation of that estimate, sqrt(2 mean_p s^4 / n)/M^2,
    quoted as a bias sqrt(.).
  * The relative variance of one run V_r = mean_p v_r / M^2. After n runs the relative
    MSE is B^2 + V/n, so the time to a relative RMSE e is
        t(e) = t_run * V_r / (e^2 - B_r^2)     (never, when B_r >= e)
    with t_run the render seconds per run (wall, and CPU/2: user + system of all threads,
    halved, robust to a shared machine's load). B_r enters t(e) only where it is resolved
    (its estimate above twice the estimate's standard deviation); an unresolved B_r is
    reported and taken as 0, so that noise in the bias estimate does not slow an unbiased
    renderer down.
  * The signed bias of the lit mean, mean_p dbar/M, with its standard error from the
    spread of the K paired run means.

Usage: equal-error.py TAG [--methods hybrid,hybrid-paper] [--dir out/mitsuba]
  -> TAG-equal-error.json and TAG-equal-error.md
"""

import argparse
import json
import math
import os

import numpy as np

from compare import lit_pixels, load_exrs

TARGETS = (0.05, 0.02, 0.01)


def load_runs(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def renderer(d, tag, name, label):
    runs = load_runs(os.path.join(d, f"{tag}-{name}-runs.jsonl"))
    pattern = os.path.join(d, f"{tag}-{name}-s*.exr")
    _, x = load_exrs(pattern)
    if len(x) < 2:
        raise SystemExit(f"equal-error.py: need at least 2 runs matching {pattern}, found {len(x)}")
    if len(runs) != len(x):
        raise SystemExit(f"equal-error.py: {tag}-{name}: {len(x)} images but {len(runs)} run records")
    load = np.array([r.get("load_seconds", 0.0) for r in runs])
    load_cpu = np.array([r.get("load_cpu_seconds", 0.0) for r in runs])
    seconds = np.array([r["seconds"] for r in runs]) - load
    cpu = (np.array([r["cpu_seconds"] for r in runs]) - load_cpu) / 2.0
    return {"label": label, "x": x, "k": len(x), "spp": runs[0]["spp"],
            "seconds": float(seconds.mean()), "cpu_half": float(cpu.mean()),
            "mean": x.mean(0), "var": x.var(0, ddof=1)}


def score(r, ref_runs, lit, mean_lit):
    """r's scores against the reference runs ref_runs (K images paired with r's runs)."""
    d = (r["x"] - ref_runs)[:, lit]
    k = r["k"]
    dbar = d.mean(0)
    s2 = d.var(0, ddof=1) / k
    bias2 = (np.mean(dbar * dbar) - np.mean(s2)) / mean_lit**2
    resolution = math.sqrt(math.sqrt(2.0 * np.mean(s2 * s2) / lit.sum())) / mean_lit
    run_means = d.mean(1)
    signed = float(dbar.mean() / mean_lit)
    signed_se = float(run_means.std(ddof=1) / math.sqrt(k) / mean_lit)
    v = float(r["var"][lit].mean() / mean_lit**2)
    resolved = bias2 > 2.0 * resolution**2
    b2 = bias2 if resolved else 0.0

    def to(e, t):
        return t * v / (e * e - b2) if e * e > b2 else None

    return {"runs": r["k"], "spp": r["spp"], "seconds_per_run": r["seconds"],
            "cpu_half_seconds_per_run": r["cpu_half"], "rel_rmse_one_run": math.sqrt(v),
            "rms_bias": math.sqrt(max(bias2, 0.0)), "rms_bias_resolution": resolution,
            "bias_resolved": bool(resolved),
            "mean_bias": signed, "mean_bias_se": signed_se,
            "seconds_to": {str(e): to(e, r["seconds"]) for e in TARGETS},
            "cpu_half_seconds_to": {str(e): to(e, r["cpu_half"]) for e in TARGETS}}


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tag")
    ap.add_argument("--methods", default="hybrid", help="our methods besides pure MC, comma-separated")
    ap.add_argument("--dir", default="out/mitsuba")
    args = ap.parse_args()
    d, tag = args.dir, args.tag

    mc = renderer(d, tag, "ours", "ours, mc")
    mi = renderer(d, tag, "mi", "Mitsuba volpath")
    methods = [m for m in args.methods.split(",") if m]
    others = [renderer(d, tag, m, f"ours, {m}") for m in methods]
    if mc["mean"].shape != mi["mean"].shape:
        raise SystemExit("equal-error.py: our images and Mitsuba's differ in size")

    c, lit, _ = lit_pixels(mc["mean"], mi["mean"])
    mean_lit = float(c[lit].mean())

    for r in [mi] + others:
        if r["k"] != mc["k"]:
            raise SystemExit(f"equal-error.py: {r['label']} has {r['k']} runs and our MC "
                             f"{mc['k']}; the runs are paired by seed")
    pooled = 0.5 * (mc["x"] + mi["x"])
    rows = [score(mc, mi["x"], lit, mean_lit), score(mi, mc["x"], lit, mean_lit)]
    rows += [score(o, pooled, lit, mean_lit) for o in others]
    labels = [mc["label"], mi["label"]] + [o["label"] for o in others]
    for row, label in zip(rows, labels):
        row["renderer"] = label

    out = {"tag": tag, "lit_pixels": int(lit.sum()), "mean_lit": mean_lit, "rows": rows}
    with open(os.path.join(d, f"{tag}-equal-error.json"), "w") as f:
        json.dump(out, f, indent=1)

    def fmt(t):
        return "never" if t is None else f"{t:,.0f} s" if t >= 100 else f"{t:.1f} s"

    L = [f"# {tag}: time to equal relative RMSE, bias included\n",
         f"{int(lit.sum())} lit pixels, mean lit value {mean_lit:.5g}. Bias against the unbiased "
         "renderers' mean (our MC against Mitsuba, Mitsuba against our MC); RMS bias with the "
         "noise removed, ± its resolution.\n",
         "| renderer | runs × spp | s per run | CPU/2 s per run | rel. RMSE of one run | "
         "mean bias | RMS bias | to 5 % | to 2 % | to 1 % | to 1 %, CPU/2 |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        L.append(f"| {r['renderer']} | {r['runs']} × {r['spp']} | {r['seconds_per_run']:.2f} | "
                 f"{r['cpu_half_seconds_per_run']:.2f} | {r['rel_rmse_one_run']:.4f} | "
                 f"{100 * r['mean_bias']:+.2f} ± {100 * r['mean_bias_se']:.2f} % | "
                 f"{100 * r['rms_bias']:.2f} ± {100 * r['rms_bias_resolution']:.2f} %"
                 f"{'' if r['bias_resolved'] else ' (not resolved)'} | " +
                 " | ".join(fmt(r["seconds_to"][str(e)]) for e in TARGETS) +
                 f" | {fmt(r['cpu_half_seconds_to']['0.01'])} |")
    base = rows[0]["seconds_to"]
    L.append("")
    for r in rows[1:]:
        ratios = []
        for e in TARGETS:
            t = r["seconds_to"][str(e)]
            ratios.append("—" if t is None else f"{base[str(e)] / t:.2f}×")
        L.append(f"- {r['renderer']}: speed to equal error over our MC (5 %, 2 %, 1 %): " +
                 ", ".join(ratios))
    md = "\n".join(L) + "\n"
    with open(os.path.join(d, f"{tag}-equal-error.md"), "w") as f:
        f.write(md)
    print(md)


if __name__ == "__main__":
    main()
