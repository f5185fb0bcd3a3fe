"""A caption file beside every figure (issue 17): <stem>.caption.md says which paper figure it
stands for, which runs and sizes it shows (from analysis.json and groups.csv), the burst window,
and the fits drawn (from fits.csv: model, method and the fitted values with their bootstrap
errors; degenerate or failed fits are named as such)."""
import math
import os

from common import LIMITS, dirs, read, read_json

# stem → (paper figure, what it shows, the fits.csv observable drawn in it)
FIGURES = {
    "force_{l}": ("Fig. 3", "plate force F/F_max against time, one curve per m (first seed)", None),
    "damage_vs_m": ("Fig. 4", "damage at the force peak D(m), mean over runs ± standard error, with D = B + A m^−μ", "damage_vs_m"),
    "burst_series_{l}": ("Fig. 5", "burst sizes against time in one run", None),
    "burst_size_{l}": ("Figs. 6, 7 (insets)", "burst-size distributions P(Δ) per m", "burst_size"),
    "collapse_{l}": ("Figs. 6, 7 (main panels)", "data collapse of P(Δ) with the mean burst size", "burst_size"),
    "waiting_time_{l}": ("Figs. 8, 9", "waiting-time distributions P(T) per m", "waiting_time"),
    "ctj_{l}": ("Figs. 11, 12", "crack-tip jump lengths p(l_CTJ) per m", "ctj"),
    "nucleation_{l}": ("Figs. 13, 14", "nucleation lengths p(l_nucl) per m", "nucleation"),
    "damage_profile_{l}": ("Fig. 15", "damage profile d(r) ahead of the crack tip per m", "damage_profile"),
    "quasi_static_{l}": (None, "quasi-static avalanche sizes (the breaks of one load advance, no time window) per m, "
                         "and the loading times Δδ/v0 between consecutive avalanches", "avalanche_size"),
}


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def main():
    analysis, out = dirs()
    meta = read_json(analysis)
    groups = read(analysis, "groups.csv")
    fits = read(analysis, "fits.csv")
    runs = read(analysis, "runs.csv")
    t_corr = sorted({round(fnum(r["t_corr"]), 6) for r in runs if "t_corr" in r})
    written = []
    for pattern, (paper, what, obs) in FIGURES.items():
        limits = LIMITS if "{l}" in pattern else [None]
        for lim in limits:
            stem = pattern.format(l=lim) if lim else pattern
            lims = [lim] if lim else [l for l in LIMITS if meta["limits"].get(l)]
            if paper is None and not any(f["observable"] == obs and f["limit"] in lims for f in fits):
                continue  # a figure beyond the paper that this analysis has no data for (not drawn)
            lines = [f"# {stem}", "",
                     f"Stands for the paper's {paper}: {what}." if paper else f"Beyond the paper: {what}.", ""]
            for l in lims:
                info = meta["limits"].get(l) or {}
                per_m = ", ".join(f"m = {g['m']:g}: {int(g['runs'])}" for g in groups if g["limit"] == l)
                lines.append(f"- {l}: {info.get('system', '?')}; runs per m: {per_m}.")
            if t_corr:
                lines.append(f"- Burst window t_corr = {', '.join(f'{t:g}' for t in t_corr)} τ.")
            if obs:
                obs_shown = (obs, "waiting_load") if obs == "avalanche_size" else (obs,)
                shown = [f for f in fits if f["observable"] in obs_shown and (lim is None or f["limit"] == lim)]
                models = {}
                for f in shown:
                    key = (f["limit"], f["pool"], str(f["m"]), f["observable"], f["model"], f["method"])
                    models.setdefault(key, []).append(f)
                if models:
                    lines.append("- Fits:")
                for (l, pool, _, ob, model, method), ps in sorted(models.items(), key=lambda kv: str(kv[0])):
                    if len(obs_shown) > 1:
                        model = f"{ob}: {model}"
                    m = ps[0]["m"]
                    where = f"m = {m:g}" if isinstance(m, float) and math.isfinite(m) else f"pooled ({pool})"
                    status = ps[0]["status"]
                    if status != "ok":
                        lines.append(f"  - {l}, {where}: {model} ({method}) failed: {status}")
                        continue
                    vals = []
                    for p in ps:
                        v, e = fnum(p["value"]), fnum(p["se_boot"])
                        s = f"{p['param']} = {v:.3g}" + (f" ± {e:.2g}" if math.isfinite(e) else "")
                        if str(p["degenerate"]) in ("1", "1.0"):
                            s += " (degenerate)"
                        vals.append(s)
                    lines.append(f"  - {l}, {where}: {model} ({method}): " + "; ".join(vals))
            name = stem + ".caption.md"
            with open(os.path.join(out, name), "w") as fh:
                fh.write("\n".join(lines) + "\n")
            written.append(name)
    print(" ".join(written))


if __name__ == "__main__":
    main()
