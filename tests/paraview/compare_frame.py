#!/usr/bin/python3
"""ParaView's screenshot of a run against crackle's own frame of the same step (issue 21).

    compare_frame.py PARAVIEW.png CRACKLE.png --crop X0,Y0,X1,Y1 [--json OUT]

--crop is the bar pane of crackle's frame as fractions of its width and height, from the top left
(render.view = "both": 0,0,0.66,0.58; "bar": 0,0,1,0.68; frame_renderer.cpp, layout()).

In each image the specimen is segmented by colour: the grains' grey fill and the beams' colours
(yellow, orange, red, green, blue), not the white background, the plates' slate, black lines and
text, nor the magenta tip marker. Within the specimen's bounding box:
  - the outline: the bounding box's aspect ratio, and the top and bottom edges per column
    (as fractions of the box height), columns 5-95 % of the width;
  - the crack: per column, the share of background between the top and bottom edge. The crack is
    where that share peaks, and its depth is the peak share.
Both images show the same state, so these must agree. The tolerances follow from what differs
between the two renderers, not the physics: pixel rounding (±2 px at ~700 px across: 0.6 %),
line widths (crackle draws beams 2-6 px wide, ParaView 2 px, so the grey share of a column
differs), lighting, and the markers crackle draws on broken beams inside the opened crack (discs
of ~10 px, ParaView has none: measured 0.58 against 0.45 open share on the demo). Aspect ratio:
4 %; edge profiles: mean |difference| 0.04 of the height; crack position: 0.02 of the length (a
grain is ~0.025 of the demo bar); crack depth: 0.25 (an uncracked bar differs by ~0.5).
Exit 1 and name the measure when one is outside.
"""
import argparse
import json
import sys

import matplotlib.image as mpimg
import numpy as np

TOL = {"aspect": 0.04, "top_edge": 0.04, "bottom_edge": 0.04, "crack_x": 0.02, "crack_depth": 0.25}


def load(path):
    img = mpimg.imread(path)
    if img.dtype != np.float32 and img.dtype != np.float64:
        img = img.astype(np.float64) / 255.0
    return img[..., :3].astype(np.float64)


def specimen_mask(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    hi, lo = img.max(axis=2), img.min(axis=2)
    sat = hi - lo
    white = lo > 0.93
    grey_fill = (sat < 0.08) & (hi > 0.55) & ~white  # grains: light grey, shaded in ParaView
    coloured = (sat > 0.25) & (hi > 0.35)            # beams: the strain colour code
    magenta = (r > 0.6) & (b > 0.6) & (g < 0.4)      # tip marker, tip window outline
    return (grey_fill | coloured) & ~magenta, white


def measures(img):
    mask, white = specimen_mask(img)
    # Rows and columns that cross the specimen: at least a tenth of the fullest one (text, scale
    # bar and other thin marks stay below).
    per_row, per_col = mask.sum(axis=1), mask.sum(axis=0)
    rows = np.where(per_row > 0.1 * per_row.max())[0]
    cols = np.where(per_col > 0.1 * per_col.max())[0]
    if len(rows) < 10 or len(cols) < 10:
        raise ValueError("no specimen found")
    y0, y1, x0, x1 = rows[0], rows[-1], cols[0], cols[-1]
    box = mask[y0:y1 + 1, x0:x1 + 1]
    bg = white[y0:y1 + 1, x0:x1 + 1]
    h, w = box.shape
    n = 200
    top = np.full(n, np.nan)
    bottom = np.full(n, np.nan)
    gap = np.zeros(n)
    for k in range(n):
        c = min(w - 1, int((k + 0.5) * w / n))
        ys = np.where(box[:, c])[0]
        if len(ys) < 2:
            gap[k] = 1.0
            continue
        top[k], bottom[k] = ys[0] / h, ys[-1] / h
        gap[k] = bg[ys[0]:ys[-1] + 1, c].mean()
    inner = slice(int(0.05 * n), int(0.95 * n))
    k_crack = int(np.argmax(gap[inner])) + inner.start
    return {
        "box_px": [int(x0), int(y0), int(w), int(h)],
        "aspect": w / h,
        "top": top,
        "bottom": bottom,
        "gap": gap,
        "crack_x": (k_crack + 0.5) / n,
        "crack_depth": float(gap[k_crack]),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("paraview")
    ap.add_argument("crackle")
    ap.add_argument("--crop", required=True)
    ap.add_argument("--json")
    a = ap.parse_args()
    pv = load(a.paraview)
    cr = load(a.crackle)
    fx0, fy0, fx1, fy1 = (float(v) for v in a.crop.split(","))
    H, W = cr.shape[:2]
    cr = cr[int(fy0 * H):int(fy1 * H), int(fx0 * W):int(fx1 * W)]
    try:
        m_pv, m_cr = measures(pv), measures(cr)
    except ValueError as e:
        print("compare_frame: %s" % e)
        return 1
    n = len(m_pv["top"])
    inner = slice(int(0.05 * n), int(0.95 * n))
    # Columns near the crack are left out of the edge profiles (the two faces are drawn differently).
    keep = np.ones(n, bool)
    for m in (m_pv, m_cr):
        k = int(m["crack_x"] * n)
        keep[max(0, k - 8):k + 9] = False
    keep[:inner.start] = keep[inner.stop:] = False

    def profile_diff(key):
        d = np.abs(m_pv[key] - m_cr[key])[keep]
        d = d[np.isfinite(d)]
        return float(d.mean()) if len(d) else float("inf")

    diff = {
        "aspect": abs(m_pv["aspect"] - m_cr["aspect"]) / m_cr["aspect"],
        "top_edge": profile_diff("top"),
        "bottom_edge": profile_diff("bottom"),
        "crack_x": abs(m_pv["crack_x"] - m_cr["crack_x"]),
        "crack_depth": abs(m_pv["crack_depth"] - m_cr["crack_depth"]),
    }
    report = {
        "paraview": {k: m_pv[k] for k in ("box_px", "aspect", "crack_x", "crack_depth")},
        "crackle": {k: m_cr[k] for k in ("box_px", "aspect", "crack_x", "crack_depth")},
        "difference": diff,
        "tolerance": TOL,
    }
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=2)
    bad = [k for k in TOL if not diff[k] <= TOL[k]]
    for k in TOL:
        print("  %-12s paraview %-8s crackle %-8s |difference| %.4f (tolerance %.2f)%s" % (
            k, "%.4f" % m_pv.get(k, np.nan) if k in m_pv and np.isscalar(m_pv[k]) else "-",
            "%.4f" % m_cr.get(k, np.nan) if k in m_cr and np.isscalar(m_cr[k]) else "-",
            diff[k], TOL[k], "  FAIL" if k in bad else ""))
    if bad:
        print("compare_frame: the screenshot and the frame differ in %s" % ", ".join(bad))
        return 1
    print("compare_frame: same outline and crack (%s vs %s)" % (a.paraview, a.crackle))
    return 0


if __name__ == "__main__":
    sys.exit(main())
