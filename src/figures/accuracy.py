"""Accuracy against cost (issue 6): |error| of each observable against the wall time per run, one
panel per observable, with the Pareto front marked. Only draws DIR/accuracy.csv, which
`crackle accuracy` wrote; every number comes from that file.

Usage: /usr/bin/python3 accuracy.py ACCURACY_CSV OUT_PREFIX   (writes OUT_PREFIX.png and .pdf)
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TITLES = {
    "peak_force": "peak force $F_{max}$ [$E_b l_p t$]",
    "peak_time": "time of peak (at base $v_0$) [$\\tau$]",
    "damage_at_peak": "damage at peak $D$",
    "bursts": "number of bursts",
    "tau": "burst exponent $\\tau$ (pooled)",
    "energy_residual": "energy residual / plate work",
}
STYLE = {  # knob: (colour, marker, legend)
    "time_step": ("tab:blue", "o", "integrator@Δt fraction"),
    "loading_speed": ("tab:orange", "s", "loading speed $v_0$"),
    "resolution": ("tab:green", "^", "cells across $L_c$"),
    "effects": ("tab:red", "D", "effect left out"),
    "bonded_overlap": ("tab:purple", "v", "bonded overlap model"),
}


def num(v):
    try:
        return float(v)
    except ValueError:
        return math.nan


def main():
    if len(sys.argv) != 3:
        sys.exit(f"usage: {os.path.basename(sys.argv[0])} ACCURACY_CSV OUT_PREFIX")
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    observables = []
    for r in rows:
        if r["observable"] not in observables:
            observables.append(r["observable"])
    ncol = 3
    nrow = math.ceil(len(observables) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.5 * nrow), squeeze=False)
    for ax, obs in zip(axes.flat, observables):
        sel = [r for r in rows if r["observable"] == obs]
        pts = [r for r in sel if r["is_reference"] != "1" and math.isfinite(num(r["wall_s"]))]
        errs = [abs(num(r["error"])) for r in pts if math.isfinite(num(r["error"])) and num(r["error"]) != 0]
        scat = [num(r["scatter"]) for r in sel if r["is_reference"] == "1" and num(r["scatter"]) > 0]
        positive = errs + scat
        floor = (min(positive) / 10.0) if positive else 1e-6
        for knob, (colour, marker, label) in STYLE.items():
            kp = [r for r in pts if r["knob"] == knob]
            refs = [r for r in sel if r["knob"] == knob and r["is_reference"] == "1"]
            if not kp and not refs:
                continue
            xs, ys, es, zeros = [], [], [], []
            for r in kp:
                e = abs(num(r["error"]))
                if not math.isfinite(e):
                    continue
                if e == 0:
                    zeros.append(num(r["wall_s"]))
                    continue
                xs.append(num(r["wall_s"]))
                ys.append(e)
                se = num(r["error_se"])
                es.append(se if math.isfinite(se) else 0.0)
                ax.annotate(r["value"].replace("=off", ""), (xs[-1], e), textcoords="offset points", xytext=(3, 3),
                            fontsize=5.5, color=colour)
            if xs:
                lo = [min(e, y - floor * 0.5) for e, y in zip(es, ys)]  # keep the bars on a log axis
                ax.errorbar(xs, ys, yerr=[lo, es], fmt=marker, color=colour, ms=4.5, lw=0.7, capsize=1.5,
                            label=label)
            if zeros:
                ax.plot(zeros, [floor] * len(zeros), "v", color=colour, ms=4.5)
            for r in refs:
                s = num(r["scatter"])
                if s > 0:
                    ax.axhline(s, color=colour, ls=":", lw=0.9)
                ax.plot([num(r["wall_s"])], [floor], "*", color=colour, ms=8, mec="k", mew=0.4)
        front = sorted((num(r["wall_s"]), abs(num(r["error"]))) for r in pts if r["pareto"] == "1")
        front = [(x, max(y, floor)) for x, y in front if math.isfinite(x) and math.isfinite(y)]
        if front:
            fx, fy = zip(*front)
            ax.step(fx, fy, where="post", color="k", lw=1.0, alpha=0.6, label="Pareto front")
            ax.plot(fx, fy, "o", mfc="none", mec="k", ms=8, mew=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(bottom=floor * 0.6)
        ax.set_title(TITLES.get(obs, obs), fontsize=9)
        ax.set_xlabel("wall time per run [s]", fontsize=8)
        ax.set_ylabel("|error| vs reference", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(observables):]:
        ax.axis("off")
    handles, labels = [], []
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    extra = [plt.Line2D([], [], color="grey", ls=":", label="scatter over seeds (reference)"),
             plt.Line2D([], [], color="grey", marker="*", ls="", ms=8, mec="k", label="reference (error 0)"),
             plt.Line2D([], [], color="grey", marker="v", ls="", label="error exactly 0")]
    fig.legend(handles + extra, labels + [e.get_label() for e in extra], loc="lower center", ncol=4, fontsize=7,
               frameon=False, bbox_to_anchor=(0.5, -0.01))
    fig.suptitle("crackle: accuracy against cost (error bars: standard error of the paired mean)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    for ext in ("png", "pdf"):
        fig.savefig(f"{sys.argv[2]}.{ext}", dpi=150)


if __name__ == "__main__":
    main()
