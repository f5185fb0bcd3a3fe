// The body of the bonded-neighbour contact kernel (neighbour_batch.hpp), written once for every
// vector width: the file that includes it defines, for its target, the lane type V, the mask type
// M, kLanes and the operations load, store, splat, lt, le, eq, both, either, but_not, sel, keep,
// vsqrt, vabs and no_lanes (a mask with no lane set), all lane by lane and correctly rounded, so
// that every width gives the same bits. It defines run_lanes<Damping, Friction> in the including
// file's anonymous namespace.
// NOLINTBEGIN
/// d(x) = cross(e, x - p): > 0 left of the line through p along e.
inline V side(V px, V py, V ex, V ey, V x, V y) { return ex * (y - py) - ey * (x - px); }

/// Cyrus–Beck: restrict the parameter interval [lo, hi] of the segment a + t (b - a) to the
/// closed half-plane d ≥ 0, given d at its ends; `out` is set in lanes where the segment lies
/// wholly outside. da = db makes both conditions false, so t = ±inf or NaN from 0/0 is never
/// taken.
inline void constrain(V da, V db, V& lo, V& hi, M& out) {
  const V t = da / (da - db);
  const V zero = splat(0.0);
  const M a_out = lt(da, zero), b_out = lt(db, zero);
  lo = sel(both(but_not(a_out, b_out), lt(lo, t)), t, lo);
  hi = sel(both(but_not(b_out, a_out), lt(t, hi)), t, hi);
  out = either(out, both(a_out, b_out));
}

/// Contour sums of O (twice the area, first moments times six) and the clipped ends of P_i's
/// chain counted in boundary order (s1, s2: the first two).
struct Sums {
  V a2, mx, my, n, s1x, s1y, s2x, s2y;
  // (A constructor written out: an implicit one would not get the target pragma.)
  Sums() : a2(splat(0.0)), mx(a2), my(a2), n(a2), s1x(a2), s1y(a2), s2x(a2), s2y(a2) {}
  void crossing(M f, V x, V y) {
    const M first = both(f, eq(n, splat(0.0))), second = both(f, eq(n, splat(1.0)));
    s1x = sel(first, x, s1x);
    s1y = sel(first, y, s1y);
    s2x = sel(second, x, s2x);
    s2y = sel(second, y, s2y);
    n += keep(f, splat(1.0));
  }
  /// Edge p → q of the contour, in lanes `on`.
  void edge(M on, V px, V py, V qx, V qy) {
    const V c = keep(on, px * qy - py * qx);
    a2 += c;
    mx += (px + qx) * c;
    my += (py + qy) * c;
  }
  /// The part of edge a → b inside three half-planes (d values at a and at b).
  void piece(V ax, V ay, V bx, V by, V da0, V db0, V da1, V db1, V da2, V db2) {
    V lo = splat(0.0), hi = splat(1.0);
    M out = no_lanes();
    constrain(da0, db0, lo, hi, out);
    constrain(da1, db1, lo, hi, out);
    constrain(da2, db2, lo, hi, out);
    const V ex = bx - ax, ey = by - ay;
    // An unclipped end is the vertex itself, so that consecutive parts meet exactly.
    const M lo_cut = lt(splat(0.0), lo), hi_cut = lt(hi, splat(1.0));
    const V px = sel(lo_cut, ax + lo * ex, ax), py = sel(lo_cut, ay + lo * ey, ay);
    const V qx = sel(hi_cut, ax + hi * ex, bx), qy = sel(hi_cut, ay + hi * ey, by);
    const M live = but_not(lt(lo, hi), out);
    edge(live, px, py, qx, qy);
    crossing(both(live, lo_cut), px, py);
    crossing(both(live, hi_cut), qx, qy);
  }
};

template <bool Damping, bool Friction>
void group(NeighbourLanes& L, std::size_t l, const ContactParams& p, double min_area) {
  // Coordinates relative to the lane's origin, P_i's shared-edge vertex a[1] (the subtractions the
  // scalar path makes, so the same bits).
  const V ox = load(&L.ax[1][l]), oy = load(&L.ay[1][l]);
  const V a0x = load(&L.ax[0][l]) - ox, a0y = load(&L.ay[0][l]) - oy, a1x = ox - ox, a1y = oy - oy;
  const V a2x = load(&L.ax[2][l]) - ox, a2y = load(&L.ay[2][l]) - oy, a3x = load(&L.ax[3][l]) - ox;
  const V a3y = load(&L.ay[3][l]) - oy;
  const V b0x = load(&L.bx[0][l]) - ox, b0y = load(&L.by[0][l]) - oy, b1x = load(&L.bx[1][l]) - ox;
  const V b1y = load(&L.by[1][l]) - oy, b2x = load(&L.bx[2][l]) - ox, b2y = load(&L.by[2][l]) - oy;
  const V b3x = load(&L.bx[3][l]) - ox, b3y = load(&L.by[3][l]) - oy;
  // Edge directions of the two chains.
  const V fa0x = a1x - a0x, fa0y = a1y - a0y, fa1x = a2x - a1x, fa1y = a2y - a1y;
  const V fa2x = a3x - a2x, fa2y = a3y - a2y;
  const V fb0x = b1x - b0x, fb0y = b1y - b0y, fb1x = b2x - b1x, fb1y = b2y - b1y;
  const V fb2x = b3x - b2x, fb2y = b3y - b2y;
  // d of i's vertices against j's three edge lines (dA<line><vertex>).
  const V dA00 = side(b0x, b0y, fb0x, fb0y, a0x, a0y), dA01 = side(b0x, b0y, fb0x, fb0y, a1x, a1y);
  const V dA02 = side(b0x, b0y, fb0x, fb0y, a2x, a2y), dA03 = side(b0x, b0y, fb0x, fb0y, a3x, a3y);
  const V dA10 = side(b1x, b1y, fb1x, fb1y, a0x, a0y), dA11 = side(b1x, b1y, fb1x, fb1y, a1x, a1y);
  const V dA12 = side(b1x, b1y, fb1x, fb1y, a2x, a2y), dA13 = side(b1x, b1y, fb1x, fb1y, a3x, a3y);
  const V dA20 = side(b2x, b2y, fb2x, fb2y, a0x, a0y), dA21 = side(b2x, b2y, fb2x, fb2y, a1x, a1y);
  const V dA22 = side(b2x, b2y, fb2x, fb2y, a2x, a2y), dA23 = side(b2x, b2y, fb2x, fb2y, a3x, a3y);
  // The certificate tests of neighbour_overlap (d_j of P_i's chain: dA1k, P_j's shared edge is its
  // line 1; P_i's shared edge is a1 → a2): where they fail, the general clipper decides.
  const V zero = splat(0.0);
  const M sep = both(le(dA11, zero), le(dA12, zero));  // L_j separates: no contact
  const M cert_ok =
      both(both(le(vabs(load(&L.dphi[l])), load(&L.kappa[l])), lt(dA11, load(&L.margin_i[l]))),
           either(sep, both(lt(side(a1x, a1y, fa1x, fa1y, b1x, b1y), load(&L.margin_j[l])),
                            both(lt(dA10, zero), lt(dA13, zero)))));
  // The part of ∂O on P_i: the three chain edges clipped by j's lines. With two crossings it
  // runs from s1 (where ∂P_i enters P_j) to s2 (where it leaves).
  Sums o;
  o.piece(a0x, a0y, a1x, a1y, dA00, dA01, dA10, dA11, dA20, dA21);
  o.piece(a1x, a1y, a2x, a2y, dA01, dA02, dA11, dA12, dA21, dA22);
  o.piece(a2x, a2y, a3x, a3y, dA02, dA03, dA12, dA13, dA22, dA23);
  // The part on P_j runs on from s2 along P_j's chain back to s1, through those of its
  // shared-edge ends b1, b2 that lie inside P_i (the certificate puts b0 and b3 outside P_i's
  // shared-edge line). Closing the contour through the same s1, s2 keeps it exactly closed.
  const M in1 = both(both(le(zero, side(a0x, a0y, fa0x, fa0y, b1x, b1y)), le(zero, side(a1x, a1y, fa1x, fa1y, b1x, b1y))),
                     le(zero, side(a2x, a2y, fa2x, fa2y, b1x, b1y)));
  const M in2 = both(both(le(zero, side(a0x, a0y, fa0x, fa0y, b2x, b2y)), le(zero, side(a1x, a1y, fa1x, fa1y, b2x, b2y))),
                     le(zero, side(a2x, a2y, fa2x, fa2y, b2x, b2y)));
  const M all = eq(zero, zero);
  V px = o.s2x, py = o.s2y;
  o.edge(in1, px, py, b1x, b1y);
  px = sel(in1, b1x, px);
  py = sel(in1, b1y, py);
  o.edge(in2, px, py, b2x, b2y);
  px = sel(in2, b2x, px);
  py = sel(in2, b2y, py);
  o.edge(all, px, py, o.s1x, o.s1y);

  // Area and centroid (relative to the origin).
  const V area = splat(0.5) * o.a2;
  const M nonzero = but_not(all, eq(o.a2, zero));
  const V three_a2 = splat(3.0) * o.a2;
  const V cx = sel(nonzero, o.mx / three_a2, zero), cy = sel(nonzero, o.my / three_a2, zero);
  // Status: no crossing of ∂P_j is no contact (neither chain can lie inside the other under the
  // certificate); two crossings are the generic overlap; anything else goes back.
  const M two = eq(o.n, splat(2.0)), none = eq(o.n, zero);
  const M contact = but_not(both(two, le(splat(min_area), area)), sep);
  // The chord s1 → s2 and its normal n, oriented from i to j (set_normal).
  const V dx = o.s2x - o.s1x, dy = o.s2y - o.s1y;
  const V best = dx * dx + dy * dy;
  const M chord_ok = lt(splat(1e-18) * area, best);
  const M back = but_not(either(but_not(all, either(two, none)), but_not(contact, chord_ok)), sep);
  const V len = vsqrt(sel(chord_ok, best, splat(1.0)));
  V nx = dy / len, ny = (zero - dx) / len;
  const V rix = load(&L.rix[l]) - ox, riy = load(&L.riy[l]) - oy, rjx = load(&L.rjx[l]) - ox;
  const V rjy = load(&L.rjy[l]) - oy;
  const M flip = lt(nx * (rjx - rix) + ny * (rjy - riy), zero);
  nx = sel(flip, zero - nx, nx);
  ny = sel(flip, zero - ny, ny);
  // contact_force_scaled, lane by lane.
  const V aix = cx - rix, aiy = cy - riy, ajx = cx - rjx, ajy = cy - rjy;
  const V ri = vsqrt(aix * aix + aiy * aiy), rj = vsqrt(ajx * ajx + ajy * ajy);
  const V rs = ri + rj;
  const M rs_pos = lt(zero, rs);
  const V lc_raw = sel(rs_pos, splat(4.0) * ri * rj / sel(rs_pos, rs, splat(1.0)), zero);
  const V lc = sel(lt(lc_raw, splat(p.min_length)), splat(p.min_length), lc_raw);
  const V fn_el = splat(p.stiffness) * area / lc;
  V fn = fn_el, ft = zero;
  const V wi = load(&L.wi[l]), wj = load(&L.wj[l]);
  const V vix = load(&L.vix[l]) + wi * (zero - aiy), viy = load(&L.viy[l]) + wi * aix;
  const V vjx = load(&L.vjx[l]) + wj * (zero - ajy), vjy = load(&L.vjy[l]) + wj * ajx;
  const V vrx = vjx - vix, vry = vjy - viy;
  const V tx = zero - ny, ty = nx;
  const V vn = vrx * nx + vry * ny, vt = vrx * tx + vry * ty;
  V fn_damp = zero;
  if constexpr (Damping || Friction) {
    const V c = load(&L.damp[l]);
    if constexpr (Damping) {
      const V x = fn_el - splat(p.gamma_n) * c * vn;
      fn = sel(lt(zero, x), x, zero);
      fn_damp = fn - fn_el;
    }
    if constexpr (Friction) {
      const V a = splat(p.gamma_t) * c * vabs(vt), b = splat(p.mu) * fn;
      const V mag = sel(lt(b, a), b, a);
      ft = sel(lt(zero, vt), zero - mag, sel(lt(vt, zero), mag, zero));
    }
  }
  // Lanes without a contact (and those handed back) get zeros: the caller adds them unread.
  const M on = but_not(both(contact, cert_ok), back);
  const V fjx = fn * nx + ft * tx, fjy = fn * ny + ft * ty;
  store(&L.fjx[l], keep(on, fjx));
  store(&L.fjy[l], keep(on, fjy));
  store(&L.tau_j[l], keep(on, ajx * fjy - ajy * fjx));
  store(&L.tau_i[l], keep(on, zero - (aix * fjy - aiy * fjx)));
  store(&L.p_el[l], keep(on, (zero - fn_el) * vn));
  store(&L.p_dis[l], keep(on, zero - (fn_damp * vn + ft * vt)));
  store(&L.area[l], keep(on, area));
  store(&L.status[l],
        sel(cert_ok,
            sel(back, splat(NeighbourLanes::kHandBack),
                sel(contact, splat(NeighbourLanes::kContact), splat(NeighbourLanes::kNone))),
            splat(NeighbourLanes::kGeneric)));
}

template <bool Damping, bool Friction>
void run_lanes(NeighbourLanes& L, const ContactParams& p, double min_area) {
  // Lanes past n up to the next multiple of kLanes: all zeros, so d = 0 everywhere and nothing is
  // selected (their outputs are not read).
  for (std::size_t l = L.n; l % kLanes != 0; ++l) {
    for (std::size_t k = 0; k < 4; ++k) L.ax[k][l] = L.ay[k][l] = L.bx[k][l] = L.by[k][l] = 0.0;
    L.rix[l] = L.riy[l] = L.rjx[l] = L.rjy[l] = 0.0;
    L.vix[l] = L.viy[l] = L.wi[l] = L.vjx[l] = L.vjy[l] = L.wj[l] = L.damp[l] = 0.0;
    L.kappa[l] = L.margin_i[l] = L.margin_j[l] = L.dphi[l] = 0.0;
  }
  for (std::size_t l = 0; l < L.n; l += kLanes) group<Damping, Friction>(L, l, p, min_area);
}

// NOLINTEND
