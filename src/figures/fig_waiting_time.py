"""Figs. 8, 9: waiting-time distributions P(T) (end-to-start, unfiltered burst sequence) per m.
Main panel: low disorder (m above the split) with the pooled MLE of f on T ≥ T_min; right panel:
high disorder with its own pooled fit (waiting_time_<limit>.pdf/png)."""
from common import legend_outside, main_and_side, Fits, colours, curve, dirs, plt, pm, points, read, read_json, save, select, system_note, limits_with_runs

analysis, out = dirs()
hist = read(analysis, "waiting_time.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)
split = meta["options"]["high_disorder_m"]


def panel(ax, limit, ms, cols, pool, small=False):
    for m, c in zip(ms, cols):
        x, y, e = points(select(hist, limit=limit, pool="m", m=m, variant="end_to_start"))
        ax.errorbar(x, y, yerr=e, fmt="o", ms=2.5 if small else 4, color=c, label=f"m = {m:g}", lw=0.6)
    p = fits.get(limit, pool, None, "waiting_time", "powerlaw_stretched_cutoff", "mle")
    cx, cy = curve(curves, limit=limit, pool=pool, observable="waiting_time", model="powerlaw_stretched_cutoff",
                   method="mle")
    if p and cx:
        ax.plot(cx, cy, "k-", lw=1, label=rf"{pool} pool: $\tau_T$ = {pm(p, 'tau')}, $\delta$ = {pm(p, 'delta')}")
    g = fits.get(limit, pool, None, "waiting_time", "gamma_truncated", "mle")
    gx, gy = curve(curves, limit=limit, pool=pool, observable="waiting_time", model="gamma_truncated")
    if g and gx and not small:
        ax.plot(gx, gy, "k:", lw=1, label=rf"gamma: k = {pm(g, 'k')}")
    ax.set_xscale("log")
    ax.set_yscale("log")


for limit, ms in limits_with_runs(meta):
    cols = dict(zip(ms, colours(len(ms))))
    low = [m for m in ms if m > split]
    high = [m for m in ms if m <= split]
    main, inset = (low, high) if low else (high, [])
    # The high-disorder distributions beside the low-disorder ones, where an inset would cover data.
    if inset:
        fig, ax, ins = main_and_side()
    else:
        fig, ax = plt.subplots()
    panel(ax, limit, main, [cols[m] for m in main], "low" if low else "high")
    ax.set_xlabel(r"waiting time $T$ [$\tau$]")
    ax.set_ylabel(r"$P(T)$")
    pa = fits.get(limit, "all", None, "waiting_time", "powerlaw_stretched_cutoff", "mle")
    ax.set_title(f"{limit} limit: {'low' if low else 'high'} disorder (m > {split:g})" if low else
                 f"{limit} limit: high disorder (m ≤ {split:g})", fontsize=9)
    if pa:
        ax.text(0.02, 0.02, rf"all m: $\tau_T$ = {pm(pa, 'tau')}", transform=ax.transAxes, fontsize=7)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    if inset:
        panel(ins, limit, inset, [cols[m] for m in inset], "high", small=True)
        ins.set_xlabel(r"waiting time $T$ [$\tau$]")
        ins.set_ylabel(r"$P(T)$")
        legend_outside(ins)
        ph = fits.get(limit, "high", None, "waiting_time", "powerlaw_stretched_cutoff", "mle")
        ins.set_title(rf"high disorder (m ≤ {split:g})" + (rf": $\tau_T$ = {pm(ph, 'tau')}" if ph else ""), fontsize=8)
    save(fig, out, f"waiting_time_{limit}")
