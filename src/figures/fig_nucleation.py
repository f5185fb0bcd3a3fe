"""Figs. 13, 14: nucleation lengths p(l_nucl) (FPZ extension by a break beyond it, sampled while
the crack spans 0.4–0.6 L_c) against l_nucl/L_c, per m, with the pooled fit of l^-κ e^-l/b
(nucleation_<limit>.pdf/png)."""
from common import legend_outside, Fits, dirs, plt, pm, points, read, read_json, save, select, system_note, limits_with_runs, with_colours

analysis, out = dirs()
hist = read(analysis, "nucleation.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)
for limit, ms in limits_with_runs(meta):
    fig, ax = plt.subplots()
    for m, c in with_colours(ms):
        x, y, e = points(select(hist, limit=limit, pool="m", m=m, variant="from_fpz"), xkey="x_frac", ykey="density_frac")
        p = fits.get(limit, "m", m, "nucleation", "powerlaw_exp_cutoff", "mle")
        ax.errorbar(x, y, yerr=e, fmt="o", ms=4, color=c, lw=0.6,
                    label=f"m = {m:g}" + (rf": $\kappa$ = {pm(p, 'tau')}" if p else ""))
    p = fits.get(limit, "all", None, "nucleation", "powerlaw_exp_cutoff", "mle")
    sel = select(curves, limit=limit, pool="all", observable="nucleation", model="powerlaw_exp_cutoff", method="mle")
    if p and sel:
        ax.plot([r["x_frac"] for r in sel], [r["y_frac"] for r in sel], "k-", lw=1,
                label=rf"all m: $\kappa$ = {pm(p, 'tau')}, b = {pm(p, 'b', 1)} beams")
    q = fits.get(limit, "all", None, "nucleation", "powerlaw_bounded", "mle")
    if q:
        ax.plot([], [], " ", label=rf"all m, pure power law on 1..N: $\kappa$ = {pm(q, 'tau')}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$l_{nucl}/L_c$")
    ax.set_ylabel(r"$p(l_{nucl}/L_c)$")
    ax.set_title(f"nucleation lengths at crack ≈ L_c/2, {limit} limit", fontsize=9)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    save(fig, out, f"nucleation_{limit}")
