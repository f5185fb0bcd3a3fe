#!/usr/bin/env python3
"""Checks of the physics on an analysed ensemble (issue 17, "CI checks that can fail on physics").

    physics_checks.py ANALYSIS_DIR [--expect-fail]

ANALYSIS_DIR is the output of `crackle analyze` (analysis.json, fits.csv, damage_vs_m.csv,
burst_size.csv). Every check prints one line, PASS or FAIL, with the measured value and the
threshold. Exit code 0 when all pass (or, with --expect-fail, when at least one fails: the
control ensemble without disorder must not pass), 1 otherwise.

The thresholds come from the quasi-static ensemble of the CI bar (docs/data/ensemble/ci, 20 seeds
so far; docs/validation.md "CI checks"): each one lies outside the range that 6-seed subsets of
that ensemble reach, on the side that the physics must not reach.
"""
import csv
import json
import math
import os
import sys

# Burst sizes, stretching limit: the exponent τ_Δ^s of the per-m fits, with the window of the
# checks (analysis --t-corr, .ci/figures), averaged over m. The paper has 1.3 ± 0.2; 6-seed
# subsets of the CI ensemble give TAU_S_RANGE (docs/validation.md).
TAU_S_RANGE = (0.8, 2.6)
# D(m) falls with m when D at the smallest m exceeds D at the largest by this many combined standard
# errors (or the fit's A by two): two in the stretching limit, where 6-seed subsets of the CI
# ensemble give 3.6–6.5; zero in the bending limit, where they give 1.0–2.8 (see check 1).
TREND_ERRORS = {"stretching": 2.0, "bending": 0.0}
# The largest stretching burst must exceed this (issue 17): a crack that runs through the bar in
# one burst, not single breaks.
MIN_LARGEST_BURST_S = 10
# At most one break per step in the stretching limit: the fraction of break steps with > 1.
MAX_MULTI_BREAK_S = 0.01
# The coherence filter (h/Δ > 2 l_p, model-brief V5) removes ≈ 0 of the stretching bursts.
MAX_FILTERED_S = 0.02


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    ana = argv[1]
    expect_fail = "--expect-fail" in argv[2:]
    a = json.load(open(os.path.join(ana, "analysis.json")))
    fits = read_csv(os.path.join(ana, "fits.csv"))
    dvm = read_csv(os.path.join(ana, "damage_vs_m.csv"))
    sizes = read_csv(os.path.join(ana, "burst_size.csv"))
    results = []

    def check(name, ok, detail):
        results.append(bool(ok))
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {detail}")

    def validation(prefix):
        for r in a["validation"]:
            if r["quantity"].startswith(prefix):
                return r
        return None

    # 1. D(m) falls with m: A of D(m) = B + A m^-mu above zero by two bootstrap errors.
    for lim in ("stretching", "bending"):
        par = {f["param"]: f for f in fits if f["limit"] == lim and f["observable"] == "damage_vs_m"
               and f["model"] == "offset_powerlaw"}
        A = par.get("A")
        if A is None or A["status"] != "ok":
            check(f"D(m) falls with m, {lim}", False, "no fit of D(m) = B + A m^-mu")
            continue
        v, e = fnum(A["value"]), fnum(A["se_boot"])
        deg = A["degenerate"] == "1" or par.get("mu", {}).get("degenerate") == "1"
        fit_ok = not deg and math.isfinite(v) and math.isfinite(e) and v > 2.0 * e
        # With 6 seeds the bootstrap error of A can blow up where μ is loose (measured in CI:
        # A^s = 0.31 ± 0.79 while D fell from 0.33 to 0.03); the model-free form of the same
        # statement, D at the smallest m above D at the largest by two combined standard errors,
        # then decides.
        rows = sorted((fnum(r["m"]), r) for r in dvm if r["limit"] == lim)
        drop, de = math.nan, math.nan
        if len(rows) >= 2:
            lo, hi = rows[0][1], rows[-1][1]
            drop = fnum(lo["D_mean"]) - fnum(hi["D_mean"])
            de = math.hypot(fnum(lo["D_se"]), fnum(hi["D_se"]))
        # The bending trend is weak on the CI bar once D is taken before the crack runs (docs/model.md
        # #33): over the 30 committed seeds D^b falls by 0.205 ± 0.055 (3.7 errors) from m = 1 to 50, but
        # in the five disjoint 6-seed subsets by 0.095 … 0.367, 1.0 to 2.8 errors, so two errors would
        # fail three of them. Bending asks for a drop above zero (true in all five); the control with no
        # disorder has the same D at every m, a drop of exactly 0, and fails it.
        need = TREND_ERRORS[lim]
        trend_ok = math.isfinite(drop) and drop > need * de
        check(f"D(m) falls with m, {lim}", fit_ok or trend_ok,
              f"A = {v:.4g} ± {e:.3g}{' (fit degenerate)' if deg else ''}; D(m_min) - D(m_max) = {drop:.3f} ± {de:.3f} "
              f"(need A > 2 errors or the drop > {need:g} errors)")

    # 2. The bending D lies above the stretching D at every m. (By two combined errors fails at
    # m = 1 in 6-seed subsets of the 20-seed ensemble: there D^s = 0.35 ± 0.22 run to run.)
    by = {(r["limit"], fnum(r["m"])): r for r in dvm}
    ms = sorted({m for (lim, m) in by if lim == "stretching"} & {m for (lim, m) in by if lim == "bending"})
    if not ms:
        check("bending D above stretching D", False, "no m with both limits")
    for m in ms:
        b, s = by[("bending", m)], by[("stretching", m)]
        d = fnum(b["D_mean"]) - fnum(s["D_mean"])
        e = math.hypot(fnum(b["D_se"]), fnum(s["D_se"]))
        check(f"bending D above stretching D, m = {m:g}", d > 0.0,
              f"D^b - D^s = {fnum(b['D_mean']):.3f} - {fnum(s['D_mean']):.3f} = {d:.3f} ± {e:.3f} (need > 0)")

    # 3. Stretching bursts: the largest one, and the exponent in its interval.
    largest = max((fnum(r["x"]) for r in sizes if r["limit"] == "stretching" and r.get("variant", "filtered") == "filtered"
                   and fnum(r["count"]) > 0), default=0.0)
    check("largest stretching burst", largest > MIN_LARGEST_BURST_S, f"Δ_max = {largest:g} (need > {MIN_LARGEST_BURST_S})")
    # The exponent: τ of the per-m fits a Δ^-τ exp(-(Δ/b)^δ) (maximum likelihood) whose τ and b are
    # results, averaged over m. (The fit with one cutoff shape shared by all m does not converge on
    # the CI bar: its N ≈ 37 leaves 1–1.5 decades.)
    taus = {}
    for f in fits:
        if (f["limit"] == "stretching" and f["pool"] == "m" and f["observable"] == "burst_size"
                and f["model"] == "powerlaw_stretched_cutoff" and f["method"] == "mle" and f["status"] == "ok"):
            taus.setdefault(f["m"], {})[f["param"]] = f
    good = {m: fnum(p["tau"]["value"]) for m, p in taus.items()
            if "tau" in p and p["tau"]["degenerate"] != "1" and p.get("b", {}).get("degenerate") != "1"}
    tau = sum(good.values()) / len(good) if good else math.nan
    listed = ", ".join(f"m = {fnum(m):g}: {v:.2f}" for m, v in sorted(good.items(), key=lambda kv: fnum(kv[0])))
    check("τ_Δ^s (mean of the per-m fits)", TAU_S_RANGE[0] <= tau <= TAU_S_RANGE[1] and len(good) >= 2,
          f"{tau:.3g} from {len(good)} m ({listed}; need {TAU_S_RANGE[0]} … {TAU_S_RANGE[1]} from ≥ 2 m; paper 1.3 ± 0.2)")

    # 4. At most one break per step in the stretching limit.
    r = validation("steps with > 1 break / steps with breaks, stretching")
    v = fnum(r["value"]) if r else math.nan
    check("≤ 1 break per step, stretching", v <= MAX_MULTI_BREAK_S, f"{v:.4g} of the break steps (need ≤ {MAX_MULTI_BREAK_S})")

    # 5. The filter removes ≈ 0 of the stretching bursts, more of the bending ones.
    rs = validation("fraction of bursts removed by h/Δ > 2 l_p, stretching")
    rb = validation("fraction of bursts removed by h/Δ > 2 l_p, bending")
    fs, fb = (fnum(rs["value"]) if rs else math.nan), (fnum(rb["value"]) if rb else math.nan)
    check("filter, stretching ≈ 0", fs <= MAX_FILTERED_S, f"{fs:.4g} removed (need ≤ {MAX_FILTERED_S})")
    check("filter, bending > stretching", fb > fs, f"{fb:.4g} removed against {fs:.4g}")

    passed = all(results)
    print(f"{sum(results)} of {len(results)} checks passed")
    if expect_fail:
        print("expected to fail:", "it failed" if not passed else "IT PASSED")
        return 0 if not passed else 1
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
