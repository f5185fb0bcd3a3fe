"""Fig. 3: F/F_max against t of one representative run per m (force_<limit>.pdf/png)."""
from common import legend_outside, dirs, plt, read, read_json, save, select, system_note, limits_with_runs, with_colours

analysis, out = dirs()
rows = read(analysis, "force.csv")
meta = read_json(analysis)
for limit, ms in limits_with_runs(meta):
    fig, ax = plt.subplots()
    for m, c in with_colours(ms):
        sel = select(rows, limit=limit, m=m)
        if not sel:
            continue
        t = [r["t"] for r in sel]
        ax.plot(t, [r["F_over_Fmax"] for r in sel], color=c, lw=0.6, alpha=0.6)
        ax.plot(t, [r["F_smooth_over_Fmax"] for r in sel], color=c, lw=1.4, label=f"m = {m:g} ({sel[0]['run']})")
        g = [g for g in meta["groups"] if g["limit"] == limit and g["m"] == m][0]
        if g.get("t_peak") is not None:
            ax.axvline(g["t_peak"], color=c, ls=":", lw=0.8)
        ax.axvline(g["t_tot"], color=c, ls="--", lw=0.8)
    ax.set_xlabel(r"$t$ [$\tau$]")
    ax.set_ylabel(r"$F/F_{max}$")
    ax.set_ylim(bottom=0)
    ax.set_title(f"loading curve, {limit} limit (dotted: smoothed peak, dashed: $t_{{tot}}$)", fontsize=9)
    legend_outside(ax, title=system_note(meta, limit), title_fontsize=7)
    save(fig, out, f"force_{limit}")
