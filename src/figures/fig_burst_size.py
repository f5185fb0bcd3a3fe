"""Figs. 6, 7: burst-size distributions P(Δ) per m with the MLE of f(Δ) = a Δ^-τ exp(-(Δ/b)^δ)
on 1..N (burst_size_<limit>), and the data collapse P = Δ̄^β f(Δ/Δ̄^α) with f fitted to the
collapsed points as the paper did (collapse_<limit>; beside it: the raw distributions, where the paper has an inset)."""
from common import legend_outside, main_and_side, Fits, colours, curve, dirs, pm, points, read, read_json, save, select, system_note, limits_with_runs

analysis, out = dirs()
hist = read(analysis, "burst_size.csv")
coll = read(analysis, "burst_size_collapse.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)


def raw(ax, limit, ms, cols, fit_legend, small=False):
    for m, c in zip(ms, cols):
        x, y, e = points(select(hist, limit=limit, m=m, variant="filtered"))
        lab = f"m = {m:g}"
        p = fits.get(limit, "m", m, "burst_size", "powerlaw_stretched_cutoff", "mle")
        if fit_legend and p:
            lab += rf": $\tau$ = {pm(p, 'tau')}, $\delta$ = {pm(p, 'delta')}, b = {pm(p, 'b', 1)}"
        ax.errorbar(x, y, yerr=e, fmt="o", ms=2.5 if small else 4, color=c, label=lab, capsize=0, lw=0.6)
        cx, cy = curve(curves, limit=limit, pool="m", m=m, observable="burst_size", model="powerlaw_stretched_cutoff",
                       method="mle")
        if fit_legend and cx:
            ax.plot(cx, cy, "-", color=c, lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")


def collapsed(ax, limit, ms, cols, small=False):
    for m, c in zip(ms, cols):
        sel = select(coll, limit=limit, m=m)
        ax.plot([r["x"] for r in sel], [r["y"] for r in sel], "o", ms=2.5 if small else 4, color=c, label=f"m = {m:g}")
    cx, cy = curve(curves, limit=limit, pool="all", observable="burst_size", model="f_on_collapse")
    if cx:
        ax.plot(cx, cy, "k-", lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")


for limit, ms in limits_with_runs(meta):
    cols = colours(len(ms))
    c = fits.get(limit, "all", None, "burst_size", "collapse", "houdayer_hartmann")
    j = fits.get(limit, "all", None, "burst_size", "powerlaw_stretched_cutoff_shared", "mle")

    # The collapse beside the distributions, where an inset would cover data.
    fig, ax, side = main_and_side()
    raw(ax, limit, ms, cols, True)
    ax.set_xlabel(r"burst size $\Delta$")
    ax.set_ylabel(r"$P(\Delta)$")
    title = f"{limit} limit, coherence-filtered bursts"
    if j:
        title += rf"; shared over m: $\tau$ = {pm(j, 'tau')}, $\delta$ = {pm(j, 'delta')}"
    ax.set_title(title, fontsize=9)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    if c:
        collapsed(side, limit, ms, cols, small=True)
        side.set_xlabel(r"$\Delta/\bar\Delta^{\alpha}$")
        side.set_ylabel(r"$P(\Delta)\,\bar\Delta^{-\beta}$")
        side.set_title(rf"collapse $\alpha$ = {pm(c, 'alpha')}, $\beta$ = {pm(c, 'beta')}", fontsize=8)
    else:
        side.remove()
    save(fig, out, f"burst_size_{limit}")

    fig, ax, side = main_and_side()
    collapsed(ax, limit, ms, cols)
    ax.set_xlabel(r"$\Delta/\bar\Delta^{\alpha}$")
    ax.set_ylabel(r"$P(\Delta)\,\bar\Delta^{-\beta}$")
    if c:
        ax.set_title(rf"{limit}: $\alpha$ = {pm(c, 'alpha')}, $\beta$ = {pm(c, 'beta')} (S = {pm(c, 'S')}); "
                     rf"f: a = {pm(c, 'f_a')}, $\tau$ = {pm(c, 'f_tau')}, b = {pm(c, 'f_b')}, $\delta$ = {pm(c, 'f_delta')}",
                     fontsize=7)
    else:
        ax.set_title(f"{limit}: no collapse (needs ≥ 2 values of m with enough bursts)", fontsize=8)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    raw(side, limit, ms, cols, False, small=True)
    side.set_xlabel(r"burst size $\Delta$")
    side.set_title(r"$P(\Delta)$ before the collapse", fontsize=8)
    save(fig, out, f"collapse_{limit}")
