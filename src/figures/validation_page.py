#!/usr/bin/env python3
"""docs/validation.md from the analyses of the committed ensembles (issue 17).

    validation_page.py OUT.md VERDICTS.json LABEL=ANALYSIS_DIR [LABEL=ANALYSIS_DIR ...]
                       [--second LABEL=ANALYSIS_DIR]

Each LABEL=ANALYSIS_DIR is the output of `crackle analyze` for one bar size (the primary burst
window); the table has one column per size, in the order given. --second adds one column from
another analysis (the paper's window t_corr = 10 Δt) for the rows whose definition depends on the
burst window. VERDICTS.json maps "ID quantity" (or "ID") to the verdict text of that row; rows
without a verdict say so. Values whose fit is not a result (degenerate, failed) are in parentheses.
"""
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


def load(spec):
    label, path = spec.split("=", 1)
    a = json.load(open(os.path.join(path, "analysis.json")))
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
    lines = []
    head = "| # | quantity | paper | " + " | ".join(lab for lab, _, _, _ in sizes)
    if second:
        head += f" | {second[0]}"
    head += " | verdict |"
    lines.append(head)
    lines.append("|" + "---|" * (head.count("|") - 1))
    for k in order:
        vid, q = k
        paper = next((rows[k]["paper"] for _, _, rows, _ in sizes if k in rows), "")
        cells = [fmt(rows.get(k)) for _, _, rows, _ in sizes]
        row = f"| {vid} | {q.replace('|', chr(92) + '|')} | {paper} | " + " | ".join(cells)
        if second:
            row += " | " + (fmt(second[2].get(k)) if vid in WINDOW_IDS else "")
        first = sizes[0][2].get(k)
        auto = auto_verdict(first) if first else ""
        v = verdicts.get(f"{vid} {q}", verdicts.get(vid, ""))
        row += " | " + "; ".join(x for x in (f"{sizes[0][0]}: {auto}" if auto else "", v) if x) + " |"
        lines.append(row.replace("\n", " "))
    ens = ["| size | limit | bar | N (mean) | runs | m | system |", "|---|---|---|---|---|---|---|"]
    for lab, a, _, _ in sizes:
        for lim, info in sorted(a["limits"].items()):
            if not info:
                continue
            ms = ", ".join(f"{m:g}" for m in info.get("m", []))
            ens.append(f"| {lab} | {lim} | {info['L']:g} × {info['L_c']:g} l_p | {info['N_mean']:.0f} | {info['runs']} | {ms} | {info['system']} |")
    text = open(out + ".in").read() if os.path.exists(out + ".in") else "# Validation\n\n@ENSEMBLE@\n\n@TABLE@\n"
    text = text.replace("@ENSEMBLE@", "\n".join(ens)).replace("@TABLE@", "\n".join(lines))
    open(out, "w").write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
