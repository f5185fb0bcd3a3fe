"""Beyond the paper, quasi-static ensembles only: the avalanche sizes (every break of one load
advance, no time window) per m with the MLE of f = a s^-τ exp(-(s/b)^δ) on 1..N, and beside them
the loading times T_load = Δδ/v0 between consecutive avalanches per m with the pooled (all m)
power law × exponential cutoff and gamma fits (quasi_static_<limit>.pdf/png). Nothing is drawn
for a limit without avalanches (driven runs)."""
from common import legend_outside, main_and_side, Fits, colours, curve, dirs, pm, points, read, read_json, save, select, system_note, limits_with_runs

analysis, out = dirs()
sizes = read(analysis, "burst_size.csv")
waits = read(analysis, "waiting_time.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)

for limit, ms in limits_with_runs(meta):
    if not select(sizes, limit=limit, variant="avalanche"):
        continue
    cols = colours(len(ms))
    fig, ax, side = main_and_side()
    for m, c in zip(ms, cols):
        x, y, e = points(select(sizes, limit=limit, pool="m", m=m, variant="avalanche"))
        p = fits.get(limit, "m", m, "avalanche_size", "powerlaw_stretched_cutoff", "mle")
        lab = f"m = {m:g}" + (rf": $\tau$ = {pm(p, 'tau')}" if p else "")
        ax.errorbar(x, y, yerr=e, fmt="o", ms=4, color=c, label=lab, capsize=0, lw=0.6)
        cx, cy = curve(curves, limit=limit, pool="m", m=m, observable="avalanche_size",
                       model="powerlaw_stretched_cutoff", method="mle")
        if cx:
            ax.plot(cx, cy, "-", color=c, lw=1)
        x, y, e = points(select(waits, limit=limit, pool="m", m=m, variant="loading"))
        side.errorbar(x, y, yerr=e, fmt="o", ms=2.5, color=c, lw=0.6, label=f"m = {m:g}")
    j = fits.get(limit, "all", None, "avalanche_size", "powerlaw_stretched_cutoff_shared", "mle")
    title = f"{limit} limit, quasi-static avalanches (no time window)"
    if j:
        title += rf"; shared over m: $\tau$ = {pm(j, 'tau')}"
    ax.set_title(title, fontsize=9)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("avalanche size (breaks of one load advance)")
    ax.set_ylabel("P(size)")
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    e1 = fits.get(limit, "all", None, "waiting_load", "powerlaw_exp_cutoff", "mle")
    cx, cy = curve(curves, limit=limit, pool="all", observable="waiting_load", model="powerlaw_exp_cutoff", method="mle")
    if e1 and cx:
        side.plot(cx, cy, "k-", lw=1, label=rf"all m: $\tau$ = {pm(e1, 'tau')}, b = {pm(e1, 'b', 0)} $\tau$")
    g = fits.get(limit, "all", None, "waiting_load", "gamma_truncated", "mle")
    gx, gy = curve(curves, limit=limit, pool="all", observable="waiting_load", model="gamma_truncated")
    if g and gx:
        side.plot(gx, gy, "k:", lw=1, label=f"gamma: k = {pm(g, 'k')}")
    side.set_xscale("log")
    side.set_yscale("log")
    side.set_xlabel(r"loading time $T_{load} = \Delta\delta / v_0$ [$\tau$]")
    side.set_ylabel(r"$P(T_{load})$")
    side.set_title("between consecutive avalanches (k = 1: Poisson)", fontsize=8)
    legend_outside(side, fontsize=7)
    save(fig, out, f"quasi_static_{limit}")
