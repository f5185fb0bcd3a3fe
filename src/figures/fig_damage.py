"""Fig. 4: damage before the force peak D(m), both limits, with D = B + A m^-mu (damage_vs_m.pdf/png)."""
from common import legend_outside, LIMITS, Fits, curve, dirs, finite, pm, plt, read, read_json, save, select, group_ms

analysis, out = dirs()
rows = read(analysis, "damage_vs_m.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)
if rows:
    fig, ax = plt.subplots()
    for limit, mk, c in zip(LIMITS, ("o", "s"), ("C0", "C3")):
        sel = [r for r in select(rows, limit=limit) if finite(r["D_mean"])]
        if not sel:
            continue
        err = [r["D_se"] if finite(r["D_se"]) else 0.0 for r in sel]
        ax.errorbar([r["m"] for r in sel], [r["D_mean"] for r in sel], yerr=err, fmt=mk, color=c, ms=5, capsize=2,
                    label=f"{limit} ({meta['limits'].get(limit, {}).get('runs', 0)} runs)")
        p = fits.get(limit, "limit", None, "damage_vs_m", "offset_powerlaw", "wlsq")
        x, y = curve(curves, limit=limit, observable="damage_vs_m")
        if p and x:
            ax.plot(x, y, "-", color=c, lw=1,
                    label=rf"$B + A m^{{-\mu}}$: $\mu$ = {pm(p, 'mu')}, B = {pm(p, 'B', 3)}, A = {pm(p, 'A')}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"Weibull exponent $m$")
    ax.set_ylabel(r"damage at the force peak $D$")
    legend_outside(ax)
    save(fig, out, "damage_vs_m")
