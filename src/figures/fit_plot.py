"""`crackle fit --plot`: the empirical CCDF and the log-binned density of a data set with every
fitted law. It only draws: every number (the model curves scaled by n_tail/n, the bin-averaged
model densities) comes from the JSON that `crackle fit` wrote (analysis::fit::plot_json).

Usage: /usr/bin/python3 fit_plot.py PLOT.json OUT.png|pdf
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "power_law": ("C3", "-"),
    "power_law_exp_cutoff": ("C0", "--"),
    "power_law_stretched_cutoff": ("C2", "-."),
    "lognormal": ("C1", ":"),
    "exponential": ("C4", (0, (5, 2, 1, 2))),
}


def positive(xs, ps):
    pts = [(x, p) for x, p in zip(xs, ps) if x > 0 and p > 0]
    return [x for x, _ in pts], [p for _, p in pts]


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: fit_plot.py PLOT.json OUT.png|pdf")
    with open(sys.argv[1]) as f:
        d = json.load(f)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 4.2))
    x, p = positive(d["ccdf"]["x"], d["ccdf"]["p"])
    a1.plot(x, p, ".", color="0.35", ms=2.5, label="data")
    lim1 = (0.2 * min(p), 3.0 * max(p)) if p else None
    x, p = positive(d["density"]["x"], d["density"]["p"])
    a2.plot(x, p, "o", color="0.35", ms=3.5, mfc="none", label="data (log bins)")
    lim2 = (0.2 * min(p), 3.0 * max(p)) if p else None
    for m in d["models"]:
        colour, ls = STYLE.get(m["model"], ("k", "-"))
        x, p = positive(m["ccdf"]["x"], m["ccdf"]["p"])
        a1.plot(x, p, color=colour, ls=ls, lw=1.3, label=m["label"])
        x, p = positive(m["density"]["x"], m["density"]["p"])
        a2.plot(x, p, color=colour, ls=ls, lw=1.3, label=m["label"])
    for a in (a1, a2):
        a.set_xscale("log")
        a.set_yscale("log")
        a.axvline(d["xmin"], color="0.6", lw=0.8, ls=":")
        a.set_xlabel("x")
    # Keep the data's range in view: a law that falls off (the exponential) is cut at the bottom.
    if lim1:
        a1.set_ylim(*lim1)
    if lim2:
        a2.set_ylim(*lim2)
    a1.set_ylabel("P(X ≥ x)")
    a2.set_ylabel("p(x)" + (" (bin-averaged pmf)" if d["discrete"] else " (bin-averaged pdf)"))
    a1.set_title("CCDF; x_min = %g" % d["xmin"], fontsize=9)
    a2.set_title("log-binned density", fontsize=9)
    a1.legend(fontsize=7, loc="lower left")
    fig.suptitle(d["title"], fontsize=9)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=130)


if __name__ == "__main__":
    main()
