"""Shared by the side-by-side scripts (bench-vs-mmc.py, bench-vs-mcml.py): the machine's
load average and the mc rows of `sss bench --only walk --json`."""

import json
import subprocess
import sys


def loadavg():
    """The 1, 5 and 15 minute load averages, or "unknown" off Linux."""
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "unknown"


def sss_mc_rows(binary, seconds):
    """`sss bench --only walk` for `seconds` a row: its mc rows keyed by (ratio, g), and
    the whole report. Exits if the binary is a debug build (its rates mean nothing)."""
    cmd = [binary, "bench", "--only", "walk", "--json", "--quiet", "--seconds", str(seconds)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    report = json.loads(out)
    if report["debug_assertions"]:
        sys.exit(f"{binary} has debug assertions: build it with --release")
    return {(r["ratio"], r["g"]): r for r in report["walk"] if r["method"] == "mc"}, report
