#!/usr/bin/env python3
"""Spatial correlation of consecutive breaks before the force peak (docs/validation.md, V7a).

    python3 docs/data/ensemble/break_correlation.py ANALYSIS_DIR ENSEMBLE_DIR

ANALYSIS_DIR is the output of `crackle analyze ENSEMBLE_DIR` (its runs.csv gives each run's
t_peak by the current peak rules, docs/model.md #32-#33). For every (limit, m): the median over
all consecutive pairs of precursor breaks (t <= t_peak) of |y_{i+1} - y_i| / L_c, beside the same
median after the breaks of each run are shuffled in time (no spatial correlation: about 0.29 for
heights uniform on the weak line), and the share of pairs closer than 2 l_p. A median near the
shuffled one means the precursors break where the thresholds are weak, not next to each other:
mean-field (global) load sharing over the cross-section. Deterministic (fixed shuffle seed).
"""
import csv
import os
import random
import statistics
import sys


def main(analysis_dir, ensemble_dir):
    groups = {}
    rng = random.Random(20110427)
    with open(os.path.join(analysis_dir, "runs.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if r["t_peak"] in ("", "nan"):
                continue
            t_peak, L_c = float(r["t_peak"]), float(r["L_c"])
            with open(os.path.join(ensemble_dir, r["run"], "events.csv"), newline="") as ef:
                ev = sorted((float(e["t"]), float(e["y"])) for e in csv.DictReader(ef))
            y = [yy for t, yy in ev if t <= t_peak]
            if len(y) < 2:
                continue
            ys = y[:]
            rng.shuffle(ys)
            g = groups.setdefault((r["limit"], float(r["m"])), {"d": [], "s": [], "near": 0, "runs": 0})
            g["runs"] += 1
            for a, b in zip(y, y[1:]):
                g["d"].append(abs(b - a) / L_c)
                g["near"] += abs(b - a) < 2.0
            for a, b in zip(ys, ys[1:]):
                g["s"].append(abs(b - a) / L_c)
    print("| limit | m | runs | pairs | median \\|Δy\\|/L_c | shuffled | share < 2 l_p |")
    print("|---|---|---|---|---|---|---|")
    for (lim, m), g in sorted(groups.items()):
        n = len(g["d"])
        print(f"| {lim} | {m:g} | {g['runs']} | {n} | {statistics.median(g['d']):.3f} | "
              f"{statistics.median(g['s']):.3f} | {g['near'] / n:.2f} |")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
