"""Fig. 15: damage profile d(r) ahead of the tip when the crack first spans L_c/2, r/L_c, per m,
with the binomial MLE of A r^-ρ e^-r/r0 (damage_profile_<limit>.pdf/png)."""
from common import legend_outside, Fits, curve, dirs, finite, plt, pm, read, read_json, save, select, system_note, limits_with_runs, with_colours

analysis, out = dirs()
rows = read(analysis, "damage_profile.csv")
curves = read(analysis, "curves.csv")
fits = Fits(analysis)
meta = read_json(analysis)
for limit, ms in limits_with_runs(meta):
    fig, ax = plt.subplots()
    for m, c in with_colours(ms):
        sel = [r for r in select(rows, limit=limit, m=m) if finite(r["d"]) and r["d"] > 0]
        p = fits.get(limit, "m", m, "damage_profile", "powerlaw_exp_cutoff", "binomial_mle")
        lab = f"m = {m:g}" + (rf": $\rho$ = {pm(p, 'rho')}, $r_0/L_c$ = {pm(p, 'r0', 3)}" if p else "")
        ax.errorbar([r["r_over_Lc"] for r in sel], [r["d"] for r in sel], yerr=[r["se"] for r in sel], fmt="o", ms=4,
                    color=c, lw=0.6, label=lab)
        cx, cy = curve(curves, limit=limit, pool="m", m=m, observable="damage_profile")
        if cx:
            ax.plot(cx, cy, "-", color=c, lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$r/L_c$")
    ax.set_ylabel(r"$d(r)$")
    ax.set_title(f"damage ahead of the tip at crack = L_c/2, {limit} limit", fontsize=9)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    save(fig, out, f"damage_profile_{limit}")
