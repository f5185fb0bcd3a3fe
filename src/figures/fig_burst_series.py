"""Fig. 5: burst sizes against their start time in one run (burst_series_<limit>.pdf/png).
Main panel: from shortly before the force peak to the last break; right panel: the whole run."""
from common import legend_outside, main_and_side, dirs, plt, read, read_json, save, select, limits_with_runs

analysis, out = dirs()
rows = read(analysis, "burst_series.csv")
meta = read_json(analysis)
for limit, ms in limits_with_runs(meta):
    m = min(ms, key=lambda v: abs(v - 2.0))  # the m closest to the paper's m = 2
    sel = select(rows, limit=limit, m=m)
    if not sel:
        fig, ax = plt.subplots()
        ax.set_title(f"burst time series, {limit} limit, m = {m:g}: no bursts", fontsize=9)
        save(fig, out, f"burst_series_{limit}")
        continue
    g = [g for g in meta["groups"] if g["limit"] == limit and g["m"] == m][0]
    t = [r["t_start"] for r in sel]
    s = [r["size"] for r in sel]
    kept = [r["kept"] > 0 for r in sel]
    fig, ax, side = main_and_side()
    t0 = g["t_peak"] if g.get("t_peak") is not None else min(t)
    t0 = t0 - 0.1 * (g["t_tot"] - t0)
    ax.vlines([x for x, k in zip(t, kept) if k], 0, [y for y, k in zip(s, kept) if k], color="k", lw=0.8)
    ax.vlines([x for x, k in zip(t, kept) if not k], 0, [y for y, k in zip(s, kept) if not k], color="C3", lw=0.8,
              label="removed by the h/Δ filter")
    ax.set_xlim(t0, g["t_tot"] + 0.02 * (g["t_tot"] - t0))
    if g.get("t_peak") is not None:
        ax.axvline(g["t_peak"], color="C0", ls=":", lw=1, label="force peak")
    ax.set_xlabel(r"$t$ [$\tau$]")
    ax.set_ylabel(r"burst size $\Delta$")
    ax.set_title(f"burst time series, {limit} limit, m = {m:g}, run {sel[0]['run']}, N ≈ {g['N_mean']:.0f}", fontsize=9)
    legend_outside(ax)
    side.vlines(t, 0, s, color="k", lw=0.5)
    side.set_xlim(0, g["t_tot"] * 1.02)
    side.set_xlabel(r"$t$ [$\tau$]")
    side.set_ylabel(r"burst size $\Delta$")
    side.set_title("whole run", fontsize=8)
    save(fig, out, f"burst_series_{limit}")
