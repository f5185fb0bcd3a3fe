#!/usr/bin/env python3
"""docs/validation.md from the analyses of the committed ensembles (issue 17).

    validation_page.py OUT.md VERDICTS.json LABEL=ANALYSIS_DIR [LABEL=ANALYSIS_DIR ...]
                       [--second LABEL=ANALYSIS_DIR] [--scaling-figure STEM]

Each LABEL=ANALYSIS_DIR is the output of `crackle analyze` for one bar size (the primary burst
window); the table has one column per size, in the order given. --second adds one column from
another analysis (the paper's window t_corr = 10 Δt) for the rows whose definition depends on the
burst window. Each row gets the rule's verdict (agrees or disagrees by two combined errors) for
every size whose value has a bootstrap error, then the text that VERDICTS.json maps "ID quantity"
(or "ID") to. Values whose fit is not a result (degenerate, failed) are in parentheses.

@SCALING@ becomes the finite-size scaling of the cutoffs (beyond the paper): per (limit, m) and
size, the mean largest burst per run <Δ_max> and the fitted burst-size cutoff b, and the exponent
φ of <Δ_max> ∝ N^φ from the sizes with at least MIN_RUNS runs. --scaling-figure STEM also draws
<Δ_max>/N against N (STEM.png, STEM.pdf, STEM.caption.md).
"""
import collections
import csv
import random
import json
import math
import os
import sys

# Rows whose definition depends on the burst window (bursts, waiting times, their fits).
WINDOW_IDS = {"V5", "V6", "V6a", "V7", "V7a", "V8", "V9", "V10", "V16"}


def fmt(r):
    if r is None:
        return "–"
    v, e = r.get("value"), r.get("error")
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    s = f"{v:.3g}"
    if e is not None and isinstance(e, (int, float)) and math.isfinite(e):
        s += f" ± {e:.2g}"
    return s if r.get("usable", True) else f"({s})"


def auto_verdict(r):
    """agrees / disagrees by two combined errors, where the paper gives a number ± error or a bound."""
    if r is None or not r.get("usable", True):
        return "undetermined (no result at this size)"
    v, e = r.get("value"), r.get("error")
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        return "undetermined (no result at this size)"
    e = e if isinstance(e, (int, float)) and math.isfinite(e) else 0.0
    p = r.get("paper", "").split("(")[0].strip()
    try:
        if p.startswith(">"):
            lo = float(p[1:].replace("10^5", "1e5"))
            return "agrees" if v - 2 * e > lo else ("disagrees" if v + 2 * e < lo else "undetermined (within 2 errors of the bound)")
        if "±" in p:
            a, b = (float(x) for x in p.split("±"))
            if e > 0.5 * abs(a) and e > 2 * b:
                return f"undetermined (our error ± {e:.2g} is too large to decide)"
            d = abs(v - a)
            return "agrees" if d <= 2 * math.hypot(e, b) else f"disagrees ({d / math.hypot(e, b):.1f} combined errors)"
    except ValueError:
        pass
    return ""


MIN_RUNS = 3  # runs per (limit, m) for a size to enter the scaling fit


def largest_bursts(path):
    """{(limit, m): [largest kept burst of each run]} from runs.csv (column delta_max)."""
    best = {}
    with open(os.path.join(path, "runs.csv"), newline="") as f:
        for r in csv.DictReader(f):
            best.setdefault((r["limit"], float(r["m"])), []).append(int(r["delta_max"]))
    return best


def mean_and_boot(xs, reps=400, seed=1):
    """Mean and its bootstrap-over-runs standard error (nan for one run)."""
    n = len(xs)
    mean = sum(xs) / n
    if n < 2:
        return mean, float("nan")
    rng = random.Random(seed)
    ms = []
    for _ in range(reps):
        ms.append(sum(xs[rng.randrange(n)] for _ in range(n)) / n)
    mu = sum(ms) / reps
    return mean, math.sqrt(sum((m - mu) ** 2 for m in ms) / (reps - 1))


# One (limit, m) at one size: N, runs, the mean largest burst with its bootstrap error, and the
# burst-size cutoff b with its error (None where unresolved); sharp: δ at its upper bound.
Point = collections.namedtuple("Point", "label N runs mean err b b_err sharp")


def scaling(sizes, figure=None):
    """The finite-size table (markdown) and, with figure, the plot of <Δ_max>/N against N."""
    data = {}  # (limit, m) -> [Point, one per size]
    for lab, a, _, _ in sizes:
        n_of = {(g["limit"], float(g["m"])): g["N_mean"] for g in a["groups"]}
        cut = {}
        for f in a["fits"]:
            if f["observable"] == "burst_size" and f["model"] == "powerlaw_stretched_cutoff" and f["method"] == "mle":
                b = f["params"].get("b", {})
                degen = f.get("extra", {}).get("degenerate", {})
                if "b" in degen or b.get("value") is None:
                    continue  # no cutoff resolved
                # δ at its upper bound: a sharp cutoff at b (the burst sizes end there)
                cut[(f["limit"], float(f["m"]))] = (b.get("value"), b.get("se_boot"), "delta" in degen and f["params"]["delta"]["value"] > 1)
        for key, xs in largest_bursts(a["_path"]).items():
            mean, err = mean_and_boot(xs)
            data.setdefault(key, []).append(Point(lab, n_of.get(key, float("nan")), len(xs), mean, err,
                                                  *cut.get(key, (None, None, False))))
    lines = ["| limit | m | " + " | ".join(f"{lab}: N, runs, ⟨Δ_max⟩, b" for lab, _, _, _ in sizes) + " | φ (⟨Δ_max⟩ ∝ N^φ) |",
             "|" + "---|" * (3 + len(sizes))]
    labels = [lab for lab, _, _, _ in sizes]

    def num(v, e=None, d=3):
        if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
            return "–"
        out = f"{v:.{d}g}"
        if e is not None and isinstance(e, (int, float)) and math.isfinite(e):
            out += f" ± {e:.2g}"
        return out

    for key in sorted(data):
        rows = {r.label: r for r in data[key]}
        cells = []
        for lab in labels:
            r = rows.get(lab)
            cells.append("–" if r is None else
                         f"{r.N:.0f}, {r.runs}, {num(r.mean, r.err)}, {num(r.b, r.b_err)}{' (sharp)' if r.sharp and r.b else ''}")
        pts = [r for r in data[key] if r.runs >= MIN_RUNS and math.isfinite(r.err) and r.err > 0 and r.mean > 0]
        phi = "–"
        if len(pts) >= 2:
            # weighted least squares of log <Δ_max> on log N, weights from the bootstrap errors
            xs = [math.log(r.N) for r in pts]
            ys = [math.log(r.mean) for r in pts]
            ws = [(r.mean / r.err) ** 2 for r in pts]
            sw = sum(ws)
            xm = sum(w * x for w, x in zip(ws, xs)) / sw
            ym = sum(w * y for w, y in zip(ws, ys)) / sw
            sxx = sum(w * (x - xm) ** 2 for w, x in zip(ws, xs))
            slope = sum(w * (x - xm) * (y - ym) for w, x, y in zip(ws, xs, ys)) / sxx
            phi = f"{slope:.2f} ± {math.sqrt(1.0 / sxx):.2f} ({len(pts)} sizes)"
        lines.append(f"| {key[0]} | {key[1]:g} | " + " | ".join(cells) + f" | {phi} |")
    if figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
        for ax, lim in zip(axes, ("stretching", "bending")):
            keys = sorted(k for k in data if k[0] == lim)
            cmap = plt.get_cmap("viridis")
            for i, key in enumerate(keys):
                pts = sorted(data[key], key=lambda r: r.N)
                ns = [r.N for r in pts]
                ys = [r.mean / r.N for r in pts]
                es = [(r.err / r.N) if math.isfinite(r.err) else 0.0 for r in pts]
                ax.errorbar(ns, ys, yerr=es, marker="o", ms=4, capsize=2, color=cmap(i / max(1, len(keys) - 1)),
                            label=f"m = {key[1]:g}")
            ax.set_xscale("log")
            ax.set_xlabel("N (weak-line beams)")
            ax.set_title(f"{lim} limit")
            ax.grid(alpha=0.3, which="both")
        axes[0].set_ylabel("⟨Δ_max⟩ / N")
        axes[0].set_ylim(0, 1.05)
        handles, labs = axes[1].get_legend_handles_labels()
        fig.legend(handles, labs, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
        fig.tight_layout()
        for ext in ("png", "pdf"):
            fig.savefig(f"{figure}.{ext}", dpi=150, bbox_inches="tight")
        plt.close(fig)
        n_per_label = {lab: [r.N for v in data.values() for r in v if r.label == lab] for lab in labels}
        sizes_txt = ", ".join(f"{lab} (N ≈ {sum(ns) / max(1, len(ns)):.0f})" for lab, ns in n_per_label.items())
        with open(f"{figure}.caption.md", "w") as f:
            f.write("**Finite-size scaling of the largest burst** (beyond the paper). The mean over runs of the "
                    "largest burst of each run, divided by the number N of weak-line beams, against N, per "
                    f"Weibull shape m, for the sizes {sizes_txt}. Error bars: bootstrap over runs (none for a "
                    "single run). A constant ⟨Δ_max⟩/N means the largest burst is a fixed fraction of the weak "
                    "line (φ = 1); the exponents φ are in docs/validation.md, section Finite-size scaling. "
                    "Quasi-static driving, burst window t_corr = 5 τ, the coherence filter applied.\n")
    return "\n".join(lines)


def avalanches(sizes):
    """The quasi-static avalanche table (markdown): per (limit, m) and size, the avalanches, the
    share of single-beam ones, the mean size and τ of the MLE (bootstrap error); a last row per
    limit with τ shared over m. Sizes without quasi-static avalanches are left out."""
    per = {}  # (limit, m) -> {label: cell}
    labels = []

    def tau_of(f):
        t = f["params"]["tau"]
        e = t.get("se_boot")
        txt = f"{t['value']:.2f}" + (f" ± {e:.2f}" if isinstance(e, (int, float)) and math.isfinite(e) else "")
        degen = f.get("extra", {}).get("degenerate", {})
        return f"({txt})" if "tau" in degen else txt

    for lab, a, _, _ in sizes:
        for f in a["fits"]:
            if f["observable"] != "avalanche_size" or f["method"] != "mle":
                continue
            if lab not in labels:
                labels.append(lab)
            x = f.get("extra", {})
            if f["pool"] == "m" and f["model"] == "powerlaw_stretched_cutoff":
                cell = f"{int(f['n'])}, {x.get('single_fraction', float('nan')):.2f}, {x.get('mean_size', float('nan')):.1f}, {tau_of(f)}"
                per.setdefault((f["limit"], float(f["m"])), {})[lab] = cell
            elif f["pool"] == "all" and f["model"] == "powerlaw_stretched_cutoff_shared":
                per.setdefault((f["limit"], float("inf")), {})[lab] = f"{int(f['n'])}, –, –, {tau_of(f)}"
    if not labels:
        return "(no quasi-static ensemble)"
    lines = ["| limit | m | " + " | ".join(f"{lab}: n, P(1), mean, τ" for lab in labels) + " |",
             "|" + "---|" * (2 + len(labels))]
    for key in sorted(per):
        m = "all (shared τ)" if math.isinf(key[1]) else f"{key[1]:g}"
        lines.append(f"| {key[0]} | {m} | " + " | ".join(per[key].get(lab, "–") for lab in labels) + " |")
    return "\n".join(lines)


def load(spec):
    label, path = spec.split("=", 1)
    a = json.load(open(os.path.join(path, "analysis.json")))
    a["_path"] = path
    rows = {}
    order = []
    for r in a["validation"]:
        k = (r["id"], r["quantity"])
        if k not in rows:
            order.append(k)
        rows[k] = r
    return label, a, rows, order


def main(argv):
    args = [x for x in argv[1:]]
    second = None
    figure = None
    if "--scaling-figure" in args:
        i = args.index("--scaling-figure")
        figure = args[i + 1]
        del args[i:i + 2]
    if "--second" in args:
        i = args.index("--second")
        second = load(args[i + 1])
        del args[i:i + 2]
    out, verdict_file, specs = args[0], args[1], args[2:]
    verdicts = json.load(open(verdict_file))
    sizes = [load(s) for s in specs]
    order = []
    for _, _, _, o in sizes:
        for k in o:
            if k not in order:
                order.append(k)
    # Rows of one published number together (a size can add rows the others lack, e.g. the paper
    # size's m = 2 for V11): a stable sort by the number, V6 before V6a.
    def vkey(k):
        digits = "".join(c for c in k[0] if c.isdigit())
        return (int(digits) if digits else 999, k[0])
    order.sort(key=vkey)
    lines = []
    head = "| # | quantity | paper | " + " | ".join(lab for lab, _, _, _ in sizes)
    if second:
        head += f" | {second[0]}"
    head += " | verdict |"
    lines.append(head)
    lines.append("|" + "---|" * (head.count("|") - 1))
    noted = set()
    for k in order:
        vid, q = k
        paper = next((rows[k]["paper"] for _, _, rows, _ in sizes if k in rows), "")
        cells = [fmt(rows.get(k)) for _, _, rows, _ in sizes]
        row = f"| {vid} | {q.replace('|', chr(92) + '|')} | {paper} | " + " | ".join(cells)
        if second:
            row += " | " + (fmt(second[2].get(k)) if vid in WINDOW_IDS else "")
        # The rule's verdict for every size whose value has a bootstrap error (a size with one run
        # per m has none: no verdict from it), then the hand-written one.
        autos = []
        for lab, _, rows, _ in sizes:
            r = rows.get(k)
            if r is None:
                continue
            e = r.get("error")
            if lab != sizes[0][0] and not (isinstance(e, (int, float)) and math.isfinite(e)):
                continue
            auto = auto_verdict(r)
            if auto:
                autos.append(f"{lab}: {auto}")
        v = verdicts.get(f"{vid} {q}")
        if v is None:
            # a note shared by every row of an id is written out on its first row only
            v = verdicts.get(vid, "")
            if v and vid in noted:
                v = f"see the first {vid} row"
            noted.add(vid)
        row += " | " + "; ".join(autos + ([v.replace("|", chr(92) + "|")] if v else [])) + " |"
        lines.append(row.replace("\n", " "))
    ens = ["| size | limit | bar | N (mean) | runs | m | system |", "|---|---|---|---|---|---|---|"]
    for lab, a, _, _ in sizes:
        for lim, info in sorted(a["limits"].items()):
            if not info:
                continue
            ms = ", ".join(f"{m:g}" for m in info.get("m", []))
            ens.append(f"| {lab} | {lim} | {info['L']:g} × {info['L_c']:g} l_p | {info['N_mean']:.0f} | {info['runs']} | {ms} | {info['system']} |")
    text = open(out + ".in").read() if os.path.exists(out + ".in") else "# Validation\n\n@ENSEMBLE@\n\n@TABLE@\n"
    table = scaling(sizes, figure)
    text = text.replace("@ENSEMBLE@", "\n".join(ens)).replace("@TABLE@", "\n".join(lines)).replace("@SCALING@", table)
    text = text.replace("@AVALANCHES@", avalanches(sizes))
    # @RUNS:<size label>@: the runs of that size and their range of seeds per (limit, m).
    for lab, a, _, _ in sizes:
        per = {}
        for g in a["groups"]:
            per.setdefault(g["limit"], []).append(int(g["runs"]))
        total = sum(sum(v) for v in per.values())
        desc = "; ".join(f"{lim} {min(v)}–{max(v)} per m" if min(v) != max(v) else f"{lim} {v[0]} per m"
                         for lim, v in sorted(per.items()))
        text = text.replace(f"@RUNS:{lab}@", f"{total} runs ({desc})")
    open(out, "w").write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
