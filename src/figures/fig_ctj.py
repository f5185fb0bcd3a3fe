"""Figs. 11, 12: crack-tip jump lengths p(l_CTJ) over the whole run, per m, with the paper's forms:
bending a l^-γ + c e^-l/b (a normalised mixture), stretching a l^-γ e^-l/b (ctj_<limit>.pdf/png)."""
from common import legend_outside, Fits, curve, dirs, plt, pm, points, read, read_json, save, select, system_note, limits_with_runs, with_colours

analysis, out = dirs()
hist = read(analysis, "ctj.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)
for limit, ms in limits_with_runs(meta):
    model, par = ("mixture_powerlaw_exp", "gamma") if limit == "bending" else ("powerlaw_exp_cutoff", "tau")
    fig, ax = plt.subplots()
    for m, c in with_colours(ms):
        x, y, e = points(select(hist, limit=limit, pool="m", m=m))
        p = fits.get(limit, "m", m, "ctj", model, "mle")
        lab = f"m = {m:g}" + (rf": $\gamma$ = {pm(p, par)}, b = {pm(p, 'b', 1)}" if p else "")
        if p and limit == "bending":
            lab += f", w = {pm(p, 'w')}"
        ax.errorbar(x, y, yerr=e, fmt="o", ms=4, color=c, label=lab, lw=0.6)
        cx, cy = curve(curves, limit=limit, pool="m", m=m, observable="ctj", model=model, method="mle")
        if cx:
            ax.plot(cx, cy, "-", color=c, lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"crack-tip jump $l_{CTJ}$ [beams]")
    ax.set_ylabel(r"$p(l_{CTJ})$")
    form = r"$a l^{-\gamma} + c e^{-l/b}$" if limit == "bending" else r"$a l^{-\gamma} e^{-l/b}$"
    ax.set_title(f"crack-tip jumps, {limit} limit; fits: {form} (MLE on 1..N)", fontsize=9)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    save(fig, out, f"ctj_{limit}")
