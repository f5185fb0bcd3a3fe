// The shared-edge overlap of two bonded neighbours (shared_edge.hpp, docs/model.md #36), written
// once for every lane width: the including file defines the lane type V, the mask type M and
// splat, lt, le, both, either, but_not, sel, vsqrt, vabs, all lane by lane and correctly
// rounded, so that every width gives the same bits. No branch on the data.
//
// Frame: origin at P_i's shared-edge vertex A1, s along e = (A2 - A1)/w, y along m = ẑ × e (into
// P_i, which lies at y ≥ 0; P_j at y ≤ 0 at rest). In it A1 = (0, 0), A2 = (w, 0), P_j's edge runs
// from B1 ≈ (w, 0) to B2 ≈ (0, 0), and the overlap is the strip 0 ≤ y ≤ y_j(s) between the two
// edge lines (h(s) = y_j(s) > 0), cut at each end by the lines of the two adjacent edges, one of
// each grain. The strip's part over 0 ≤ s ≤ w is a trapezoid (or a triangle, where h changes sign);
// at each end the cut lines s = c(y) are integrated over the end's thickness 0 ≤ y ≤ H, treating
// the strip as level there (the neglected area is |slope of L_j| × (extent of the end)², third
// order in the relative motion).
// NOLINTBEGIN

/// ∫ over [y0, y1] of a linear c (values c0, c1): ∫ c, ∫ c², ∫ y c.
inline void lin_integrals(V y0, V y1, V c0, V c1, V& ic, V& ic2, V& iyc) {
  const V L = y1 - y0;
  ic += L * (c0 + c1) * splat(0.5);
  ic2 += L * (c0 * c0 + c0 * c1 + c1 * c1) * splat(1.0 / 3.0);
  iyc += L * (splat(2.0) * y0 * c0 + y0 * c1 + y1 * c0 + splat(2.0) * y1 * c1) * splat(1.0 / 6.0);
}
inline V vmax(V a, V b) { return sel(lt(a, b), b, a); }
inline V vmin(V a, V b) { return sel(lt(b, a), b, a); }

/// The cut at height y relative to s0 (a function, not a lambda: a lambda would not get the
/// including file's target pragma).
inline V end_cut(V y, V ka, V qa, V kb, V qb, V s0, bool upper) {
  const V a = ka * y + qa, b = kb * y + qb;
  return (upper ? vmin(a, b) : vmax(a, b)) - s0;
}

/// One end of the sliver: the strip 0 ≤ y ≤ H cut by the lines c_a(y) = ka y + qa and
/// c_b(y) = kb y + qb (s as a function of y), keeping s ≥ max(c_a, c_b) (upper = false, the end at
/// s = 0) or s ≤ min(c_a, c_b) (upper = true, the end at s = w), relative to the reference s0 of
/// that end. Returns the integrals of D = C − s0 over the end: ∫ D, ∫ D², ∫ y D, and the largest
/// |D| at the end (its extent), and the end's boundary crossing that the exact model's chord
/// would take (xd = its s − s0, xy = its y).
///
/// Crossings: going up the end from P_i's edge (y = 0) to P_j's (y = H), the boundary of the
/// overlap passes P_i's edge → the cut active just above y = 0 → (the other cut, past the kink) →
/// P_j's edge; each change of grain is a crossing of ∂P_i and ∂P_j: at the bottom corner when P_j's
/// cut is active there, at the kink when the active cut changes, at the top corner when P_i's cut
/// is active there. One or three of them; of three the exact model's chord takes the pair farthest
/// apart, i.e. (to first order) the one farthest out along s.
[[gnu::always_inline]] inline void sliver_end(V H, V ka, V qa, V kb, V qb, V s0, bool upper, V& iD, V& iD2, V& iyD, V& extent, V& xd,
                       V& xy) {
  const V zero = splat(0.0);
  // Where the two cut lines cross: y* = (qb - qa)/(ka - kb), clamped into [0, H].
  const V dk = ka - kb;
  const M par = le(vabs(dk), zero);
  V ys = (qb - qa) / sel(par, splat(1.0), dk);
  ys = sel(par, zero, ys);
  ys = vmin(vmax(ys, zero), H);
  const V d0 = end_cut(zero, ka, qa, kb, qb, s0, upper), ds = end_cut(ys, ka, qa, kb, qb, s0, upper);
  const V dH = end_cut(H, ka, qa, kb, qb, s0, upper);
  iD = zero;
  iD2 = zero;
  iyD = zero;
  lin_integrals(zero, ys, d0, ds, iD, iD2, iyD);
  lin_integrals(ys, H, ds, dH, iD, iD2, iyD);
  extent = vmax(vmax(vabs(d0), vabs(ds)), vabs(dH));
  // The cut of P_j (b) active at the bottom and at the top of the end.
  const V caH = ka * H + qa, cbH = kb * H + qb;
  const M b_bot = upper ? lt(qb, qa) : lt(qa, qb);
  const M b_top = upper ? lt(cbH, caH) : lt(caH, cbH);
  const M kink = either(but_not(b_bot, b_top), but_not(b_top, b_bot));
  // The farthest out of the crossings: the top corner, the kink, the bottom corner.
  const M top = but_not(eq(zero, zero), b_top);
  xd = sel(top, dH, splat(upper ? -1e300 : 1e300));
  xy = sel(top, H, zero);
  const M k_out = both(kink, upper ? lt(xd, ds) : lt(ds, xd));
  xd = sel(k_out, ds, xd);
  xy = sel(k_out, ys, xy);
  const M b_out = both(b_bot, upper ? lt(xd, d0) : lt(d0, xd));
  xd = sel(b_out, d0, xd);
  xy = sel(b_out, zero, xy);
}

/// The constants of one pair (SharedEdgeRest) and the current world positions of the shared-edge
/// ends A1, A2 (P_i) and B1, B2 (P_j), and Δ = φ_i − φ_j. Outputs: the area, the centroid and the
/// unit normal (from i to j) in the world frame, and the masks `fallback` (the model's assumptions
/// fail: the exact clipping decides), `rot` (of which: |Δ| > κ) and `contact` (area ≥ min_area,
/// no fallback).
struct SliverIn {
  V a1x, a1y, a2x, a2y, b1x, b1y, b2x, b2y, dphi;
  V w, inv_w, ki1, ki2, dj1s, dj1y, dj2s, dj2y, f0s, f0y, inv_f0sq, h_max, kappa;
};
struct SliverOut {
  V area, cx, cy, nx, ny;
  M fallback, rot, contact;
};

[[gnu::always_inline]] inline SliverOut sliver_core(const SliverIn& in, double min_area) {
  const V zero = splat(0.0), half = splat(0.5);
  // The frame of P_i's edge; |A2 − A1| = w (a rigid grain), so no square root.
  const V ex = (in.a2x - in.a1x) * in.inv_w, ey = (in.a2y - in.a1y) * in.inv_w;
  const V mx = zero - ey, my = ex;
  const V r1x = in.b1x - in.a1x, r1y = in.b1y - in.a1y, r2x = in.b2x - in.a1x, r2y = in.b2y - in.a1y;
  const V s1 = ex * r1x + ey * r1y, y1 = mx * r1x + my * r1y;
  const V s2 = ex * r2x + ey * r2y, y2 = mx * r2x + my * r2y;
  // P_j's edge B2 → B1 now and at rest (f0): the rotation of P_j relative to P_i's edge frame,
  // R(φ_j − φ_i), is the one taking f0 to f (|f| = |f0|: a rigid grain).
  const V fs = s1 - s2, fy = y1 - y2;
  const V cr = (fs * in.f0s + fy * in.f0y) * in.inv_f0sq, sr = (in.f0s * fy - in.f0y * fs) * in.inv_f0sq;
  // P_j's adjacent edges B2 → B3 (end 1) and B0 → B1 (end 2), rotated; their lines as s(y).
  const V d1s = cr * in.dj1s - sr * in.dj1y, d1y = sr * in.dj1s + cr * in.dj1y;
  const V d2s = cr * in.dj2s - sr * in.dj2y, d2y = sr * in.dj2s + cr * in.dj2y;
  // One division for the three slopes (the divider is the kernel's slowest unit).
  const V d12 = d1y * d2y, r3 = splat(1.0) / (d12 * fs);
  const V kj1 = d1s * (d2y * fs) * r3, kj2 = d2s * (d1y * fs) * r3;
  // L_j: y_j(s) = y2 + (s − s2) t; the strip's thickness at s = 0 and s = w.
  const V t = fy * d12 * r3;
  const V h0 = y2 - s2 * t, hw = y2 + (in.w - s2) * t;
  // The core: where h > 0 within [0, w]; sa, sb its ends, ha, hb ≥ 0 the thickness there.
  const M p0 = lt(zero, h0), pw = lt(zero, hw);
  const V den = h0 - hw;
  const V sx = in.w * h0 / sel(le(vabs(den), zero), splat(1.0), den);  // h = 0 here, where the signs differ
  const V sa = sel(p0, zero, sel(pw, sx, zero)), sb = sel(pw, in.w, sel(p0, sx, zero));
  const V ha = sel(p0, h0, zero), hb = sel(pw, hw, zero);
  const V L = sb - sa;
  V A = L * (ha + hb) * half;
  V Ms = L * (ha * (splat(2.0) * sa + sb) + hb * (sa + splat(2.0) * sb)) * splat(1.0 / 6.0);
  V My = L * (ha * ha + ha * hb + hb * hb) * splat(1.0 / 6.0);
  // End 1 (s = 0): P_i's line through A1, s = ki1 y, and P_j's through B2, s = s2 + (y − y2) kj1;
  // the strip keeps s ≥ both. Relative to s = 0: A −= ∫C, Ms −= ½∫C², My −= ∫yC.
  V iD, iD2, iyD, ext1, ext2, x1d, x1y, x2d, x2y;
  sliver_end(ha, in.ki1, zero, kj1, s2 - y2 * kj1, zero, false, iD, iD2, iyD, ext1, x1d, x1y);
  A = A - iD;
  Ms = Ms - half * iD2;
  My = My - iyD;
  // End 2 (s = w): P_i's line through A2, s = w + ki2 y, and P_j's through B1; s ≤ both.
  // With D = C − w: A += ∫D, Ms += ½∫D² + w∫D, My += ∫yD.
  sliver_end(hb, in.ki2, in.w, kj2, s1 - y1 * kj2, in.w, true, iD, iD2, iyD, ext2, x2d, x2y);
  A = A + iD;
  Ms = Ms + half * iD2 + in.w * iD;
  My = My + iyD;
  const M pos = lt(zero, A);
  SliverOut o;
  o.area = sel(pos, A, zero);
  // The normal: perpendicular to the chord between the two ends' crossings (where an end has no
  // strip, the sliver's apex on P_i's edge, s = sx), pointing to P_j.
  const V c1s = sel(p0, x1d, sx), c1y = sel(p0, x1y, zero);
  const V c2s = sel(pw, in.w + x2d, sx), c2y = sel(pw, x2y, zero);
  const V chs = c2s - c1s, chy = c2y - c1y;
  const V clen = vsqrt(chs * chs + chy * chy);
  // 1/A and 1/|chord| from one division.
  const V Au = sel(pos, A, splat(1.0)), cu = sel(lt(zero, clen), clen, splat(1.0));
  const V r2 = splat(1.0) / (Au * cu);
  const V iA = cu * r2, iclen = Au * r2;
  const V sc = Ms * iA, yc = My * iA;
  const V ns = chy * iclen, ny_ = (zero - chs) * iclen;
  o.cx = in.a1x + sc * ex + yc * mx;
  o.cy = in.a1y + sc * ey + yc * my;
  o.nx = ns * ex + ny_ * mx;
  o.ny = ns * ey + ny_ * my;
  // Fallbacks, each written so that NaN falls back: the rotation bound, the ends of the sliver
  // within a quarter of its length of the edge's end points, its thickness below h_max.
  o.rot = but_not(eq(zero, zero), le(vabs(in.dphi), in.kappa));
  // (A floor of 1e-9 w: a sliver of round-off length, e.g. at rest, is no reason to fall back.)
  const V quarter = vmax(splat(0.25) * L, splat(1e-9) * in.w);
  const M ends_ok = both(le(sel(p0, ext1, zero), quarter), le(sel(pw, ext2, zero), quarter));
  const M thin = both(le(ha, in.h_max), le(hb, in.h_max));
  const M some = either(p0, pw);
  // (Non-finite slopes, a cut line or P_j's edge parallel to the strip: the comparison fails.)
  const M finite = le(vabs(t) + vabs(kj1) + vabs(kj2), splat(1e300));
  const M ok = both(both(le(vabs(in.dphi), in.kappa), finite), either(but_not(eq(zero, zero), some), both(ends_ok, thin)));
  o.fallback = but_not(eq(zero, zero), ok);
  o.contact = both(ok, both(some, le(splat(min_area), o.area)));
  return o;
}

/// The contact force law of contact_force_scaled at the sliver (lane by lane): the force on j, the
/// torques, the elastic power −F_el v_n and the dissipated power, zeros where there is no contact.
struct SliverBodies {
  V rix, riy, rjx, rjy, vix, viy, wi, vjx, vjy, wj, damp;
};
struct SliverForce {
  V fjx, fjy, tau_i, tau_j, p_el, p_dis;
};
template <bool Damping, bool Friction>
[[gnu::always_inline]] inline SliverForce sliver_force(const SliverOut& o, const SliverBodies& b, const ContactParams& p) {
  const V zero = splat(0.0);
  const V aix = o.cx - b.rix, aiy = o.cy - b.riy, ajx = o.cx - b.rjx, ajy = o.cy - b.rjy;
  const V ri = vsqrt(aix * aix + aiy * aiy), rj = vsqrt(ajx * ajx + ajy * ajy);
  const V rs = ri + rj;
  // 1/l_c = min((r_i + r_j)/(4 r_i r_j), 1/min_length): l_c = max(4 r_i r_j/(r_i + r_j), min_length)
  // with one division (r_i r_j = 0 gives l_c = min_length).
  const V rr = splat(4.0) * ri * rj;
  const M rr_pos = lt(zero, rr);
  const V inv_raw = sel(rr_pos, rs / sel(rr_pos, rr, splat(1.0)), splat(1e300));
  const V inv_lc = vmin(inv_raw, splat(1.0 / p.min_length));
  const V fn_el = splat(p.stiffness) * o.area * inv_lc;
  V fn = fn_el, ft = zero;
  const V vix = b.vix + b.wi * (zero - aiy), viy = b.viy + b.wi * aix;
  const V vjx = b.vjx + b.wj * (zero - ajy), vjy = b.vjy + b.wj * ajx;
  const V vrx = vjx - vix, vry = vjy - viy;
  const V tx = zero - o.ny, ty = o.nx;
  const V vn = vrx * o.nx + vry * o.ny, vt = vrx * tx + vry * ty;
  V fn_damp = zero;
  if constexpr (Damping) {
    const V x = fn_el - splat(p.gamma_n) * b.damp * vn;
    fn = sel(lt(zero, x), x, zero);
    fn_damp = fn - fn_el;
  }
  if constexpr (Friction) {
    const V a = splat(p.gamma_t) * b.damp * vabs(vt), c = splat(p.mu) * fn;
    const V mag = sel(lt(c, a), c, a);
    ft = sel(lt(zero, vt), zero - mag, sel(lt(vt, zero), mag, zero));
  }
  const M on = o.contact;
  const V fjx = fn * o.nx + ft * tx, fjy = fn * o.ny + ft * ty;
  SliverForce f;
  f.fjx = keep(on, fjx);
  f.fjy = keep(on, fjy);
  f.tau_j = keep(on, ajx * fjy - ajy * fjx);
  f.tau_i = keep(on, zero - (aix * fjy - aiy * fjx));
  f.p_el = keep(on, (zero - fn_el) * vn);
  f.p_dis = keep(on, zero - (fn_damp * vn + ft * vt));
  return f;
}
// NOLINTEND
