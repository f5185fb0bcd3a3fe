"""Shared helpers of the figure scripts: read the tidy CSV/JSON that `crackle analyze` wrote,
and save figures as PDF and PNG. The scripts only draw; every number comes from the files.

Usage of every fig_*.py: /usr/bin/python3 fig_X.py ANALYSIS_DIR FIGDIR
"""
import csv
import json
import math
import os
import sys

import warnings

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LIMITS = ("stretching", "bending")
warnings.filterwarnings("ignore", message="Data has no positive values")
plt.rcParams.update({"figure.figsize": (6.0, 4.5), "font.size": 10, "legend.fontsize": 7,
                     "axes.grid": False, "savefig.bbox": "tight", "pdf.fonttype": 42})


def dirs():
    if len(sys.argv) != 3:
        sys.exit(f"usage: {os.path.basename(sys.argv[0])} ANALYSIS_DIR FIGDIR")
    os.makedirs(sys.argv[2], exist_ok=True)
    return sys.argv[1], sys.argv[2]


def _conv(v):
    try:
        return float(v)
    except ValueError:
        return v


def read(analysis, name):
    """Rows of ANALYSIS/name as dicts; numeric cells become floats ('nan' → nan)."""
    path = os.path.join(analysis, name)
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return [{k: _conv(v) for k, v in row.items()} for row in csv.DictReader(f)]


def read_json(analysis):
    with open(os.path.join(analysis, "analysis.json")) as f:
        return json.load(f)


def finite(x):
    return isinstance(x, float) and math.isfinite(x)


def same(a, b):
    """Equal m values (both nan for pooled rows)."""
    return (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)) or a == b


def select(rows, **kw):
    return [r for r in rows if all(same(r.get(k), v) if isinstance(v, float) else r.get(k) == v for k, v in kw.items())]


def m_values(rows, limit, pool="m"):
    return sorted({r["m"] for r in rows if r["limit"] == limit and r["pool"] == pool and finite(r["m"])})


def colours(n):
    cmap = plt.get_cmap("viridis")
    return [cmap(0.85 * i / max(1, n - 1)) for i in range(n)]


class Fits:
    """fits.csv as a lookup: get(limit, pool, m, observable, model, method) → {param: (value, se_boot, se_fit)}."""

    def __init__(self, analysis):
        self.rows = read(analysis, "fits.csv")

    def get(self, limit, pool, m, observable, model, method):
        out = {}
        for r in self.rows:
            if (r["limit"], r["pool"], r["observable"], r["model"], r["method"]) != (limit, pool, observable, model, method):
                continue
            if pool == "m" and r["m"] != m:
                continue
            if r["status"] != "ok":
                return {}
            out[r["param"]] = (r["value"], r["se_boot"], r["se_fit"], r.get("degenerate", 0.0) == 1.0)
        return out


def pm(p, name, digits=2):
    """'1.30 ± 0.12' from a fit dict (bootstrap error, else none); '(degenerate)' when the analysis
    flagged the parameter (at the edge of its search range)."""
    if name not in p or not finite(p[name][0]):
        return "?"
    v, e = p[name][0], p[name][1]
    s = f"{v:.{digits}f}" if abs(v) < 1e4 else f"{v:.3g}"
    if finite(e):
        s += f" ± {e:.{digits}f}" if abs(e) < 1e4 else f" ± {e:.2g}"
    if p[name][3]:
        s += " (degenerate)"
    return s


def curve(rows, **kw):
    sel = select(rows, **kw)
    return [r["x"] for r in sel], [r["y"] for r in sel]


def points(rows, xkey="x", ykey="density", min_count=1):
    sel = [r for r in rows if r["count"] >= min_count and finite(r[ykey]) and r[ykey] > 0]
    return [r[xkey] for r in sel], [r[ykey] for r in sel], [r["error"] * r[ykey] / r["density"] if r["density"] > 0 else 0 for r in sel]


def _guard_empty(ax):
    """A log axis without positive data cannot be drawn: switch it to linear and say so."""
    bb = ax.dataLim
    empty = not (math.isfinite(bb.x0) and math.isfinite(bb.x1) and bb.x1 >= bb.x0 and math.isfinite(bb.y0)
                 and bb.y1 >= bb.y0)
    bad_x = ax.get_xscale() == "log" and (empty or bb.x1 <= 0)
    bad_y = ax.get_yscale() == "log" and (empty or bb.y1 <= 0)
    if bad_x or bad_y or empty:
        ax.set_xscale("linear")
        ax.set_yscale("linear")
        if empty:
            ax.set_xlim(0, 1)
            ax.set_ylim(0, 1)
        ax.text(0.5, 0.5, "no samples", transform=ax.transAxes, ha="center", va="center", fontsize=8, color="0.4")


def _tidy_log(ax):
    """Log axes: no labels on minor ticks, and a y range set by the data points (markers), not by
    fitted curves that may fall to 1e-300 beyond the data."""
    from matplotlib.ticker import NullFormatter
    for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
        if scale == "log":
            axis.set_minor_formatter(NullFormatter())
    if ax.get_yscale() != "log":
        return
    ys = []
    for line in ax.get_lines():
        if line.get_marker() in (None, "None", "", " "):
            continue
        ys += [float(y) for y in line.get_ydata() if finite(float(y)) and float(y) > 0]
    if ys:
        lo, hi = min(ys), max(ys)
        ax.set_ylim(lo / 5.0, hi * 5.0)


def legend_outside(ax, **kw):
    """The legend below the axes, where it cannot cover data (issue 17)."""
    kw.setdefault("loc", "upper center")
    kw.setdefault("bbox_to_anchor", (0.5, -0.14))
    kw.setdefault("frameon", False)
    return ax.legend(**kw)


def main_and_side():
    """A figure with a main panel and a narrower one beside it, where the paper has an inset (an
    inset would cover data): (fig, main axes, side axes)."""
    fig, (ax, side) = plt.subplots(1, 2, figsize=(10.5, 4.5), gridspec_kw={"width_ratios": [3, 2]})
    return fig, ax, side


def _data_points(ax):
    """Display coordinates of every plotted point of ax (lines, markers, error-bar ends)."""
    pts = []
    for line in ax.get_lines():
        x, y = line.get_xdata(orig=False), line.get_ydata(orig=False)
        try:
            xy = np.column_stack([np.asarray(x, float), np.asarray(y, float)])
        except (TypeError, ValueError):
            continue
        keep = np.all(np.isfinite(xy), axis=1)
        if ax.get_xscale() == "log":
            keep &= xy[:, 0] > 0
        if ax.get_yscale() == "log":
            keep &= xy[:, 1] > 0
        xy = xy[keep]
        if len(xy):
            pts.append(line.get_transform().transform(xy))
    for coll in ax.collections:
        off = coll.get_offsets()
        if len(off):
            pts.append(coll.get_offset_transform().transform(off))
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def covered(fig):
    """The legends and insets that cover a plotted point of their axes: [(what, axes title)]."""
    fig.canvas.draw()
    bad = []
    for ax in fig.axes:
        pts = _data_points(ax)
        clip = ax.get_window_extent()
        if len(pts):
            pts = pts[(pts[:, 0] >= clip.x0) & (pts[:, 0] <= clip.x1) & (pts[:, 1] >= clip.y0) & (pts[:, 1] <= clip.y1)]
        boxes = []
        leg = ax.get_legend()
        if leg is not None:
            boxes.append(("legend", leg.get_window_extent()))
        for child in getattr(ax, "child_axes", []):
            boxes.append(("inset", child.get_tightbbox(fig.canvas.get_renderer())))
        for what, box in boxes:
            inside = (pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)
            if inside.any():
                bad.append((what, ax.get_title() or ax.get_ylabel()))
    return bad


def save(fig, out, stem):
    for ax in list(fig.axes) + [c for a in fig.axes for c in getattr(a, "child_axes", [])]:
        _guard_empty(ax)
        _tidy_log(ax)
    bad = covered(fig)
    if bad:
        raise RuntimeError(f"{stem}: " + "; ".join(f"the {w} covers data in '{t}'" for w, t in bad))
    for ext in ("pdf", "png"):
        fig.savefig(os.path.join(out, f"{stem}.{ext}"), dpi=150)
    plt.close(fig)
    print(f"{stem}.pdf {stem}.png")


def system_note(meta, limit):
    li = meta.get("limits", {}).get(limit, {})
    return f"{li.get('system', '')}, {li.get('runs', 0)} runs"


def group_ms(meta, limit):
    """The m values analysed for one limit (from analysis.json), whether or not a table has rows."""
    return sorted(g["m"] for g in meta["groups"] if g["limit"] == limit)

def limits_with_runs(meta):
    """(limit, the m values it has runs at) for each limit with runs, stretching first."""
    for limit in LIMITS:
        ms = group_ms(meta, limit)
        if ms:
            yield limit, ms


def with_colours(ms):
    """(m, colour) for the m values of one figure, one colour each."""
    return zip(ms, colours(len(ms)))

