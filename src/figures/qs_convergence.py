#!/usr/bin/env python3
"""Convergence of the dynamic driving to the quasi-static limit (issue 16, docs/accuracy.md).

Usage:
  qs_convergence.py collect ROOT OUT.json   # compact per-run results from sweep folders
  qs_convergence.py report  IN.json OUT.md [FIG.png]

ROOT holds ROOT/<limit>/<mode>/m=<m>/seed=<k>/ run folders (crackle sweep), mode = "qs" or
"v<speed>". For every run the compact record keeps: D(t_peak), F_peak, the breaking order (weak-line
ranks in break order), the break times, and the summary's wall time and step count.

Per (limit, m) and mode the report gives the mean over seeds of each observable, the mean of the
paired difference dynamic - quasi-static over seeds with its standard error, and the seed-to-seed
standard deviation of the quasi-static values (the scatter the differences must fall within).
The breaking order is compared by Kendall's τ between the two sequences of ranks (1 = identical).
Bursts: breaks closer in time than t_corr (τ) belong to one burst; t_corr = 0.133 τ (10 Δt of
these runs) and 2 τ. Waiting times are the gaps between bursts, compared as plate travel v0 × wait.
"""
import csv
import json
import math
import os
import re
import sys

T_CORR = (0.133, 2.0)


def read_run(path):
    with open(os.path.join(path, "summary.json")) as f:
        s = json.load(f)
    speed = None
    with open(os.path.join(path, "scene.toml")) as f:
        section = ""
        for line in f:
            line = line.strip()
            if line.startswith("["):
                section = line
            elif section == "[plates]" and line.startswith("speed"):
                speed = float(line.split("=")[1].split("#")[0])
    ev = []
    with open(os.path.join(path, "events.csv")) as f:
        for r in csv.DictReader(f):
            ev.append((float(r["t"]), int(r["rank"])))
    return {
        "D": s.get("damage_at_peak"),
        "F": s.get("peak_force"),
        "t": [e[0] for e in ev],
        "order": [e[1] for e in ev],
        "broken": s.get("broken"),
        "stop": s.get("stop_reason"),
        "wall": s.get("wall_time_s"),
        "steps": s.get("steps"),
        "dt": s.get("dt"),
        "v0": speed,
    }


def collect(root, out):
    runs = []
    for limit in sorted(os.listdir(root)):
        ld = os.path.join(root, limit)
        if not os.path.isdir(ld):
            continue
        for mode in sorted(os.listdir(ld)):
            md = os.path.join(ld, mode)
            if not os.path.isdir(md):
                continue
            for mdir in sorted(os.listdir(md)):
                mm = re.fullmatch(r"m=([0-9.]+)", mdir)
                if not mm:
                    continue
                for sdir in sorted(os.listdir(os.path.join(md, mdir))):
                    sm = re.fullmatch(r"seed=(\d+)", sdir)
                    p = os.path.join(md, mdir, sdir)
                    if not sm or not os.path.exists(os.path.join(p, "summary.json")):
                        continue
                    r = read_run(p)
                    r.update(limit=limit, mode=mode, m=float(mm.group(1)), seed=int(sm.group(1)))
                    runs.append(r)
    with open(out, "w") as f:
        json.dump({"about": __doc__.split("\n")[0], "runs": runs}, f, separators=(",", ":"))
    print(f"{len(runs)} runs -> {out}")


def bursts(t, tc):
    sizes, starts = [], []
    for k, x in enumerate(t):
        if k == 0 or x - t[k - 1] > tc:
            sizes.append(1)
            starts.append(x)
        else:
            sizes[-1] += 1
    waits = [b - a for a, b in zip(starts, starts[1:])]
    return sizes, waits


def kendall(a, b):
    # Kendall's τ between the positions of the common ranks in the two orders.
    pa = {r: i for i, r in enumerate(a)}
    pb = {r: i for i, r in enumerate(b)}
    common = [r for r in a if r in pb]
    n = len(common)
    if n < 2:
        return float("nan")
    c = d = 0
    for i in range(n):
        for j in range(i + 1, n):
            s = (pa[common[i]] - pa[common[j]]) * (pb[common[i]] - pb[common[j]])
            c += s > 0
            d += s < 0
    return (c - d) / (n * (n - 1) / 2)


def mean_se(x):
    x = [v for v in x if v is not None and not (isinstance(v, float) and math.isnan(v))]
    if not x:
        return float("nan"), float("nan"), 0
    m = sum(x) / len(x)
    if len(x) < 2:
        return m, float("nan"), len(x)
    sd = math.sqrt(sum((v - m) ** 2 for v in x) / (len(x) - 1))
    return m, sd / math.sqrt(len(x)), len(x)


def sd(x):
    m, se, n = mean_se(x)
    return se * math.sqrt(n) if n > 1 else float("nan")


def observables(r):
    o = {"D": r["D"], "F": r["F"]}
    for tc in T_CORR:
        s, w = bursts(r["t"], tc)
        o[f"nb{tc}"] = len(s)
        o[f"smax{tc}"] = max(s) if s else 0
        # In plate travel (l_p): the loading part of a wait scales as 1/v0, and the quasi-static
        # clock runs at the scene's v0, so waits are compared as v0 × wait.
        o[f"wmean{tc}"] = r["v0"] * sum(w) / len(w) if w else None
    return o


NAMES = [("D", "D(t_peak)"), ("F", "F_peak"), ("nb0.133", "bursts (0.133 τ)"), ("smax0.133", "largest burst (0.133 τ)"),
         ("nb2.0", "bursts (2 τ)"), ("wmean2.0", "mean waiting time × v0 (2 τ) [l_p]")]


def speed_of(mode):
    return float(mode[1:]) if mode.startswith("v") else 0.0


def report(inp, out, fig=None):
    with open(inp) as f:
        runs = json.load(f)["runs"]
    by = {}
    for r in runs:
        by.setdefault((r["limit"], r["m"]), {}).setdefault(r["mode"], {})[r["seed"]] = r
    lines = ["| limit | m | observable | quasi-static (mean ± s.e.) | seed scatter (s.d.) | " +
             " | ".join(["dyn − qs at v0 = " + m[1:] for m in ("v2e-3", "v6e-4", "v2e-4")]) + " |",
             "|---|---|---|---|---|---|---|---|"]
    order_lines = ["| limit | m | " + " | ".join(["Kendall τ to qs, v0 = " + m[1:] for m in ("v2e-3", "v6e-4", "v2e-4")]) +
                   " | seeds (qs / dyn) |", "|---|---|---|---|---|---|"]
    cost_lines = ["| limit | m | mode | wall time per run [s] (mean) | steps (mean) |", "|---|---|---|---|---|"]
    figdata = {}
    for (limit, m), modes in sorted(by.items()):
        qs = modes.get("qs", {})
        oq = {k: observables(r) for k, r in qs.items()}
        for key, label in NAMES:
            vq = [o[key] for o in oq.values()]
            mq, seq, nq = mean_se(vq)
            cells = []
            for mode in ("v2e-3", "v6e-4", "v2e-4"):
                dyn = modes.get(mode, {})
                diffs = []
                for seed, r in dyn.items():
                    if seed in oq and oq[seed][key] is not None and observables(r)[key] is not None:
                        diffs.append(observables(r)[key] - oq[seed][key])
                md, sed, nd = mean_se(diffs)
                cells.append(f"{md:+.3g} ± {sed:.2g} ({nd})" if nd else "—")
                if key in ("D", "F"):
                    figdata.setdefault((limit, m, key), []).append((speed_of(mode), md, sed))
            lines.append(f"| {limit} | {m:g} | {label} | {mq:.3g} ± {seq:.2g} ({nq}) | {sd(vq):.3g} | " + " | ".join(cells) + " |")
        kcells, nd_all = [], []
        for mode in ("v2e-3", "v6e-4", "v2e-4"):
            dyn = modes.get(mode, {})
            ks = [kendall(r["order"], qs[s]["order"]) for s, r in dyn.items() if s in qs]
            mk, sek, nk = mean_se(ks)
            kcells.append(f"{mk:.3f} ± {sek:.2g}" if nk else "—")
            nd_all.append(str(len(dyn)))
        order_lines.append(f"| {limit} | {m:g} | " + " | ".join(kcells) + f" | {len(qs)} / {', '.join(nd_all)} |")
        for mode in ("qs", "v2e-3", "v6e-4", "v2e-4"):
            rs = list(modes.get(mode, {}).values())
            if rs:
                cost_lines.append(f"| {limit} | {m:g} | {mode} | {mean_se([r['wall'] for r in rs])[0]:.3g} | "
                                  f"{mean_se([r['steps'] for r in rs])[0]:.3g} |")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n\n" + "\n".join(order_lines) + "\n\n" + "\n".join(cost_lines) + "\n")
    print(f"-> {out}")
    if fig:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        keys = sorted({(l, m) for (l, m, _) in figdata})
        figure, axes = plt.subplots(2, len(keys), figsize=(3.2 * len(keys), 5.5), squeeze=False)
        for c, (l, m) in enumerate(keys):
            for rr, key in enumerate(("D", "F")):
                ax = axes[rr][c]
                pts = sorted(p for p in figdata.get((l, m, key), []) if not math.isnan(p[1]))
                if pts:
                    ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[0 if math.isnan(p[2]) else p[2] for p in pts],
                                marker="o", capsize=3)
                ax.axhline(0.0, color="k", lw=0.8)
                ax.set_xscale("log")
                ax.set_xlabel("v0 [l_p/τ]")
                ax.set_ylabel(("D(t_peak)" if key == "D" else "F_peak") + " dyn − qs")
                ax.set_title(f"{l}, m = {m:g}", fontsize=9)
        figure.tight_layout()
        figure.savefig(fig, dpi=120)
        print(f"-> {fig}")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "collect":
        collect(sys.argv[2], sys.argv[3])
    elif len(sys.argv) >= 4 and sys.argv[1] == "report":
        report(sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) > 4 else None)
    else:
        print(__doc__)
        sys.exit(2)
