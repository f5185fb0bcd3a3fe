#include "geometry/convex.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace crackle::geometry {

namespace {

// Edge labels of the clipped polygon: label[k] names the boundary that the edge from vertex k
// to vertex k+1 lies on. Edges of P (the polygon being clipped) are 0..|P|-1, edges of Q (the
// clipping polygon) are -1..-|Q|. A vertex whose two edges carry labels of different signs is
// a crossing of ∂P with ∂Q (model-brief §4.1 item 2).
inline bool from_P(int label) { return label >= 0; }

// One Sutherland–Hodgman step: keep the closed half-plane d(x) = (b - a) × (x - a) >= 0, the
// left of the CCW edge a→b. With Labels, an edge that survives keeps its label and the new
// stretch along the clipping line gets `clip_label`.
//
// Points exactly on the line (d == 0) are kept without creating a duplicate, and the edge that
// leaves such a point towards the outside is relabelled as lying on the clipping line; this
// keeps the labels right when a vertex of P lies on an edge line of Q (shared edges, vertex on
// edge, identical polygons).
template <bool Labels>
void clip_step(const std::vector<Vec2>& in, const std::vector<int>& in_lab, const Vec2& a,
               const Vec2& b, int clip_label, std::vector<Vec2>& out, std::vector<int>& out_lab) {
  out.clear();
  if constexpr (Labels) out_lab.clear();
  const Vec2 ab = b - a;
  const std::size_t m = in.size();
  if (m == 0) return;
  auto emit = [&](const Vec2& x, int label) {
    out.push_back(x);
    if constexpr (Labels) out_lab.push_back(label);
  };
  double dp = cross(ab, in[m - 1] - a);
  for (std::size_t k = 0; k < m; ++k) {
    // Edge p → r, with p = in[k - 1] and r = in[k] (cyclic); its label is in_lab[k - 1].
    const std::size_t kp = (k == 0) ? m - 1 : k - 1;
    const Vec2& p = in[kp];
    const Vec2& r = in[k];
    const double dr = cross(ab, r - a);
    const int lab = Labels ? in_lab[kp] : 0;
    if (dp >= 0.0) {
      if (dr >= 0.0) {
        emit(p, lab);
      } else if (dp > 0.0) {
        emit(p, lab);
        emit(p + (dp / (dp - dr)) * (r - p), clip_label);
      } else {
        emit(p, clip_label);
      }
    } else if (dr > 0.0) {
      emit(p + (dp / (dp - dr)) * (r - p), lab);
    }
    dp = dr;
  }
}

template <bool Labels>
void clip_all(std::span<const Vec2> P, std::span<const Vec2> Q, std::vector<Vec2>& out,
              std::vector<int>& out_lab, std::vector<Vec2>& tmp, std::vector<int>& tmp_lab) {
  out.assign(P.begin(), P.end());
  if constexpr (Labels) {
    out_lab.resize(P.size());
    for (std::size_t k = 0; k < P.size(); ++k) out_lab[k] = static_cast<int>(k);
  }
  const std::size_t nq = Q.size();
  for (std::size_t k = 0; k < nq && out.size() >= 3; ++k) {
    std::swap(out, tmp);
    if constexpr (Labels) std::swap(out_lab, tmp_lab);
    clip_step<Labels>(tmp, tmp_lab, Q[k], Q[(k + 1) % nq], -static_cast<int>(k) - 1, out,
                      out_lab);
  }
  if (out.size() < 3) {
    out.clear();
    if constexpr (Labels) out_lab.clear();
  }
}

// Area and centroid of O (the polar moment of mass_properties() is not needed here), with
// vertices taken relative to the first one: the plain shoelace loses ~eps |x|² at specimen
// coordinates, which matters next to min_area.
struct AreaCentroid {
  double area;
  Vec2 centroid;
};
AreaCentroid area_centroid(const std::vector<Vec2>& poly) {
  const Vec2 o = poly[0];
  double a2 = 0.0;
  Vec2 sum(0.0, 0.0);
  for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
    const Vec2 p = poly[k] - o, q = poly[k + 1] - o;
    const double c = cross(p, q);
    a2 += c;
    sum += (p + q) * c;
  }
  if (a2 == 0.0) return {0.0, o};
  return {0.5 * a2, o + sum / (3.0 * a2)};
}

/// The contact normal from the chord s1–s2 of the two boundary crossings (|s2 − s1|² = best),
/// oriented along the line of centres dij; with fewer than two crossings or a degenerate chord
/// (nested polygon) the line of centres itself, the chord collapsed to the centroid.
inline void set_normal(Overlap& o, double best, double area, const Vec2& dij) {
  if (o.n_crossings >= 2 && best > 1e-18 * area) {
    const Vec2 chord = o.s2 - o.s1;
    o.normal = Vec2(chord.y(), -chord.x()) / std::sqrt(best);
    if (o.normal.dot(dij) < 0.0) o.normal = -o.normal;
  } else {
    if (o.n_crossings >= 2) o.n_crossings = 1;
    o.s1 = o.s2 = o.centroid;
    const double d = dij.norm();
    o.normal = d > 0.0 ? Vec2(dij / d) : Vec2(1.0, 0.0);
  }
}

// ---- allocation-free overlap --------------------------------------------------------------
//
// The same Sutherland–Hodgman step as clip_step<true>, on fixed arrays: the signed distances
// of all vertices are computed first, so that a step which cuts nothing (all d ≥ 0: the
// output would be the input, rotated by one vertex) is skipped without copying, and one that
// keeps nothing (all d < 0) ends the clipping. The emitted points and their labels are the
// ones clip_step would emit.
struct Ring {
  double x[kMaxStackVertices], y[kMaxStackVertices];
  int lab[kMaxStackVertices];
  std::size_t n = 0;
};

enum class StepResult { unchanged, clipped, empty };

/// The Sutherland–Hodgman step on `in` for signed distances d[k] of its vertices to the clip line
/// (≥ 0 inside): writes the clipped ring to `out` and returns its vertex count. Vertices created
/// on the line get `clip_label`.
inline std::size_t ring_clip_known(const Ring& in, const double* d, int clip_label, Ring& out) {
  const std::size_t m = in.n;
  std::size_t o = 0;
  auto emit = [&](double x, double y, int label) {
    out.x[o] = x;
    out.y[o] = y;
    out.lab[o] = label;
    ++o;
  };
  double dp = d[m - 1];
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t kp = (k == 0) ? m - 1 : k - 1;
    const double dr = d[k];
    const int lab = in.lab[kp];
    if (dp >= 0.0) {
      if (dr >= 0.0) {
        emit(in.x[kp], in.y[kp], lab);
      } else if (dp > 0.0) {
        emit(in.x[kp], in.y[kp], lab);
        const double s = dp / (dp - dr);
        emit(in.x[kp] + s * (in.x[k] - in.x[kp]), in.y[kp] + s * (in.y[k] - in.y[kp]), clip_label);
      } else {
        emit(in.x[kp], in.y[kp], clip_label);
      }
    } else if (dr > 0.0) {
      const double s = dp / (dp - dr);
      emit(in.x[kp] + s * (in.x[k] - in.x[kp]), in.y[kp] + s * (in.y[k] - in.y[kp]), lab);
    }
    dp = dr;
  }
  out.n = o;
  return o;
}

inline StepResult ring_clip(const Ring& in, double ax, double ay, double bx, double by, int clip_label,
                            Ring& out) {
  const double abx = bx - ax, aby = by - ay;
  const std::size_t m = in.n;
  double d[kMaxStackVertices];
  double dmin = std::numeric_limits<double>::infinity(), dmax = -dmin;
  for (std::size_t k = 0; k < m; ++k) {
    d[k] = abx * (in.y[k] - ay) - aby * (in.x[k] - ax);  // cross(b - a, x - a)
    dmin = std::min(dmin, d[k]);
    dmax = std::max(dmax, d[k]);
  }
  if (dmin >= 0.0) return StepResult::unchanged;
  if (dmax < 0.0) return StepResult::empty;
  return ring_clip_known(in, d, clip_label, out) < 3 ? StepResult::empty : StepResult::clipped;
}

/// Area, centroid, crossings, chord and normal of the overlap polygon, as in overlap(); the
/// polygon is given as coordinate and label arrays.
void finish_overlap(const double* x, const double* y, const int* lab, std::size_t m, const Vec2& Ri,
                    const Vec2& Rj, double min_area, Overlap& o) {
  o = Overlap{};
  // Area and centroid relative to the first vertex (see area_centroid).
  const double ox = x[0], oy = y[0];
  double a2 = 0.0, sx = 0.0, sy = 0.0;
  for (std::size_t k = 1; k + 1 < m; ++k) {
    const double px = x[k] - ox, py = y[k] - oy, qx = x[k + 1] - ox, qy = y[k + 1] - oy;
    const double c = px * qy - py * qx;
    a2 += c;
    sx += (px + qx) * c;
    sy += (py + qy) * c;
  }
  if (a2 == 0.0) {
    o.centroid = Vec2(ox, oy);
  } else {
    o.area = 0.5 * a2;
    o.centroid = Vec2(ox + sx / (3.0 * a2), oy + sy / (3.0 * a2));
  }
  if (!(o.area >= min_area)) return;
  o.valid = true;

  // Crossings: vertices whose incoming and outgoing edges lie on different polygons. The
  // farthest pair in index order (first pair wins ties).
  std::size_t cross_at[kMaxStackVertices];
  std::size_t count = 0;
  bool prev = from_P(lab[m - 1]);
  for (std::size_t k = 0; k < m; ++k) {
    const bool here = from_P(lab[k]);
    if (here != prev) cross_at[count++] = k;
    prev = here;
  }
  double best = -1.0;
  std::size_t ba = 0, bb = 0;
  for (std::size_t p = 0; p < count; ++p)
    for (std::size_t q = p + 1; q < count; ++q) {
      const std::size_t a = cross_at[p], b = cross_at[q];
      const double dx = x[b] - x[a], dy = y[b] - y[a];
      const double d2 = dx * dx + dy * dy;
      if (d2 > best) {
        best = d2;
        ba = a;
        bb = b;
      }
    }
  o.n_crossings = static_cast<int>(count);
  if (count >= 2) {
    o.s1 = Vec2(x[ba], y[ba]);
    o.s2 = Vec2(x[bb], y[bb]);
  }
  set_normal(o, best, o.area, Rj - Ri);
}

Overlap overlap_vectors(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                        const Vec2& Rj, double min_area, Scratch& s);

}  // namespace

Overlap overlap_from_edge(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                          const Vec2& Rj, double min_area, std::size_t first_edge) {
  const std::size_t ni = Pi.size(), nq = Pj.size();
  if (ni + nq > kMaxStackVertices || ni < 3 || nq < 3) {
    thread_local Scratch big;
    return overlap_vectors(Pi, Pj, Ri, Rj, min_area, big);
  }
  Ring r0, r1;
  Ring* cur = &r0;
  Ring* nxt = &r1;
  for (std::size_t k = 0; k < ni; ++k) {
    r0.x[k] = Pi[k].x();
    r0.y[k] = Pi[k].y();
    r0.lab[k] = static_cast<int>(k);
  }
  r0.n = ni;
  // Bounding box of the current polygon (centre c, half extents h): over the box,
  // cross(e, x - a) ≥ cross(e, c - a) - |e_x| h_y - |e_y| h_x, so a positive bound proves that
  // the step cuts nothing, at the cost of one cross product instead of one per vertex.
  bool have_box = false;
  double cx = 0.0, cy = 0.0, hx = 0.0, hy = 0.0;
  std::size_t k = first_edge % nq;
  for (std::size_t t = 0; t < nq; ++t) {
    const std::size_t k1 = k + 1 == nq ? 0 : k + 1;
    const double ax = Pj[k].x(), ay = Pj[k].y(), bx = Pj[k1].x(), by = Pj[k1].y();
    if (t > 0) {  // the first edge is chosen to cut
      if (!have_box) {
        double xlo = cur->x[0], xhi = xlo, ylo = cur->y[0], yhi = ylo;
        for (std::size_t v = 1; v < cur->n; ++v) {
          xlo = std::min(xlo, cur->x[v]);
          xhi = std::max(xhi, cur->x[v]);
          ylo = std::min(ylo, cur->y[v]);
          yhi = std::max(yhi, cur->y[v]);
        }
        cx = 0.5 * (xlo + xhi);
        cy = 0.5 * (ylo + yhi);
        hx = 0.5 * (xhi - xlo);
        hy = 0.5 * (yhi - ylo);
        have_box = true;
      }
      const double ex = bx - ax, ey = by - ay;
      if (ex * (cy - ay) - ey * (cx - ax) - std::abs(ex) * hy - std::abs(ey) * hx > 0.0) {
        k = k1;
        continue;
      }
    }
    const StepResult res = ring_clip(*cur, ax, ay, bx, by, -static_cast<int>(k) - 1, *nxt);
    if (res == StepResult::empty) return Overlap{};
    if (res == StepResult::clipped) {
      std::swap(cur, nxt);
      have_box = false;
    }
    k = k1;
  }
  Overlap o;
  finish_overlap(cur->x, cur->y, cur->lab, cur->n, Ri, Rj, min_area, o);
  return o;
}

// Certificate of two neighbours (used by neighbour_overlap and by the World's tension test).
//
// Let L_j be the line of j's shared edge, e_j its direction (CCW in j, so j is on its left) and
// d_j(x) = cross(e_j, x - Q_j0) the signed distance times |e_j| (> 0: inside j's line). A
// vertex v of P_i is the image of its rest position: v = P_i0 + R(φ_i) u with u = v⁰ - P⁰_i0,
// and e_j = R(φ_j) e⁰_j, so
//   d_j(v) = d_j(P_i0) + cross(e⁰_j, R(Δ) u),  Δ = φ_i - φ_j.
// With |R(Δ) u - u| ≤ |Δ| |u| and c_v = -cross(e⁰_j, u)/|e⁰_j| (the rest distance of v from L_j,
// > 0 on i's side):
//   d_j(v) ≤ d_j(P_i0) - |e⁰_j| (c_v - |u| |Δ|).
// With kappa ≤ ½ min_v c_v/|u_v| and |Δ| ≤ kappa, c_v - |u||Δ| ≥ ½ c_v, so every vertex other
// than i0, i0 + 1 is strictly outside L_j once d_j(P_i0) < margin_i = ½ |e⁰_j| min_v c_v. The
// same with the roles of i and j exchanged gives margin_j (vertices of P_j outside L_i, with
// reference vertex P_j0). The bounds need only the rest shapes; a vertex on the other's line
// at rest (c_v ≤ 0: a degenerate cell) leaves no certificate.
SharedEdgeCert shared_edge_certificate(std::span<const Vec2> Pi, std::span<const Vec2> Pj, std::int32_t i0,
                                       std::int32_t j0) {
  SharedEdgeCert c;
  const std::size_t ni = Pi.size(), nj = Pj.size();
  if (i0 < 0 || j0 < 0 || ni < 3 || nj < 3) return c;
  auto side = [](std::span<const Vec2> P, std::size_t a, std::span<const Vec2> Q, std::size_t q0,
                 double& kappa, double& margin) {
    // Vertices of P other than a, a + 1, against the edge line q0 → q0 + 1 of Q.
    const Vec2 e = Q[(q0 + 1) % Q.size()] - Q[q0];
    const double el = e.norm();
    double kmin = std::numeric_limits<double>::infinity(), cmin = kmin;
    for (std::size_t k = 0; k < P.size(); ++k) {
      if (k == a || k == (a + 1) % P.size()) continue;
      const Vec2 u = P[k] - P[a];
      const double cv = -cross(e, u) / el;
      if (!(cv > 0.0)) return false;
      kmin = std::min(kmin, cv / u.norm());
      cmin = std::min(cmin, cv);
    }
    kappa = 0.5 * kmin;
    margin = 0.5 * el * cmin;
    return true;
  };
  double ki = 0.0, kj = 0.0;
  if (!side(Pi, static_cast<std::size_t>(i0), Pj, static_cast<std::size_t>(j0), ki, c.margin_i)) return c;
  if (!side(Pj, static_cast<std::size_t>(j0), Pi, static_cast<std::size_t>(i0), kj, c.margin_j)) return c;
  c.i0 = i0;
  c.j0 = j0;
  c.kappa = std::min(ki, kj);
  return c;
}

ChainIndex chain_index(const SharedEdgeCert& cert, std::size_t ni, std::size_t nj) {
  const auto i0 = static_cast<std::size_t>(cert.i0), j0 = static_cast<std::size_t>(cert.j0);
  const std::size_t i1 = i0 + 1 == ni ? 0 : i0 + 1, j1 = j0 + 1 == nj ? 0 : j0 + 1;
  const std::size_t ip = i0 == 0 ? ni - 1 : i0 - 1, in = i1 + 1 == ni ? 0 : i1 + 1;
  const std::size_t j2 = j1 + 1 == nj ? 0 : j1 + 1, jp = j0 == 0 ? nj - 1 : j0 - 1;
  if (ni > kMaxChainVertices || nj > kMaxChainVertices)
    throw std::length_error("chain_index: polygons of " + std::to_string(ni) + " and " + std::to_string(nj) +
                            " vertices, more than the 256 a chain index holds");
  auto u8 = [](std::size_t k) { return static_cast<std::uint8_t>(k); };
  return ChainIndex{{u8(ip), u8(i0), u8(i1), u8(in)}, {u8(jp), u8(j0), u8(j1), u8(j2)}};
}

NeighbourResult neighbour_overlap(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                                  const Vec2& Rj, double delta_phi, const SharedEdgeCert& cert,
                                  double min_area, Overlap& out) {
  if (!(std::abs(delta_phi) <= cert.kappa)) return NeighbourResult::generic;
  const ChainIndex c = chain_index(cert, Pi.size(), Pj.size());
  const std::size_t ip = c.a[0], i0 = c.a[1], i1 = c.a[2], in = c.a[3];
  const std::size_t jp = c.b[0], j0 = c.b[1], j1 = c.b[2], j2 = c.b[3];
  // d_j of i's shared-edge end points (the same expression as ring_clip's).
  const double ax = Pj[j0].x(), ay = Pj[j0].y();
  const double ex = Pj[j1].x() - ax, ey = Pj[j1].y() - ay;
  auto dj = [&](const Vec2& v) { return ex * (v.y() - ay) - ey * (v.x() - ax); };
  const double d0 = dj(Pi[i0]), d1 = dj(Pi[i1]);
  if (!(d0 < cert.margin_i)) return NeighbourResult::generic;
  if (d0 <= 0.0 && d1 <= 0.0) return NeighbourResult::separated;  // L_j separates
  // j's far vertices outside L_i: d_i(P_j0) < margin_j.
  const double fx = Pi[i1].x() - Pi[i0].x(), fy = Pi[i1].y() - Pi[i0].y();
  if (!(fx * (Pj[j0].y() - Pi[i0].y()) - fy * (Pj[j0].x() - Pi[i0].x()) < cert.margin_j))
    return NeighbourResult::generic;
  // The chain's outer vertices must lie outside L_j (the other vertices are, by the
  // certificate). For a triangle there is one, ip = in.
  const double dp = dj(Pi[ip]), dn = Pi.size() == 3 ? dp : dj(Pi[in]);
  if (!(dp < 0.0) || !(dn < 0.0)) return NeighbourResult::generic;
  const double d[4] = {dp, d0, d1, dn};
  // P_i ∩ H(L_j): the chain i_prev → i0 → i1 → i_next (the other vertices are outside L_j),
  // as a ring for the Sutherland–Hodgman step; its closing edge joins two outside vertices and
  // emits nothing, so the emitted points are those of the step on the whole P_i (a triangle's
  // ring is the triangle: ip, i0, i1).
  Ring r0, r1, r2;
  const std::size_t m = Pi.size() == 3 ? 3 : 4;
  for (std::size_t k = 0; k < m; ++k) {
    r0.x[k] = Pi[c.a[k]].x();
    r0.y[k] = Pi[c.a[k]].y();
    r0.lab[k] = static_cast<int>(c.a[k]);
  }
  r0.n = m;
  {
    // The Sutherland–Hodgman step of ring_clip with the distances already known.
    const std::size_t o = ring_clip_known(r0, d, -static_cast<int>(j0) - 1, r1);
    if (o < 3) {
      out = Overlap{};
      return NeighbourResult::computed;
    }
  }
  // Then j's edges after and before the shared one, in the order of overlap_from_edge.
  Ring* cur = &r1;
  Ring* nxt = &r2;
  const std::size_t edges[2][2] = {{j1, j2}, {jp, j0}};
  for (const auto& e : edges) {
    const StepResult res2 = ring_clip(*cur, Pj[e[0]].x(), Pj[e[0]].y(), Pj[e[1]].x(), Pj[e[1]].y(),
                                      -static_cast<int>(e[0]) - 1, *nxt);
    if (res2 == StepResult::empty) {
      out = Overlap{};
      return NeighbourResult::computed;
    }
    if (res2 == StepResult::clipped) std::swap(cur, nxt);
  }
  finish_overlap(cur->x, cur->y, cur->lab, cur->n, Ri, Rj, min_area, out);
  return NeighbourResult::computed;
}

int find_separating_edge(std::span<const Vec2> Pi, std::span<const Vec2> Pj) {
  for (std::size_t k = 0; k < Pi.size(); ++k)
    if (edge_separates(Pi, k, Pj)) return static_cast<int>(k);
  for (std::size_t k = 0; k < Pj.size(); ++k)
    if (edge_separates(Pj, k, Pi)) return static_cast<int>(Pi.size() + k);
  return -1;
}

double separation_gap(std::span<const Vec2> Pi, std::span<const Vec2> Pj) {
  double gap = -std::numeric_limits<double>::infinity();
  auto sweep = [&gap](std::span<const Vec2> P, std::span<const Vec2> Q) {
    for (std::size_t k = 0; k < P.size(); ++k) {
      const Vec2& a = P[k];
      const Vec2 e = P[k + 1 == P.size() ? 0 : k + 1] - a;
      const double len = e.norm();
      if (!(len > 0.0)) continue;
      double nearest = std::numeric_limits<double>::infinity();
      for (const Vec2& v : Q) nearest = std::min(nearest, (e.y() * (v.x() - a.x()) - e.x() * (v.y() - a.y())) / len);
      gap = std::max(gap, nearest);
    }
  };
  sweep(Pi, Pj);
  sweep(Pj, Pi);
  return gap;
}

void clip_convex(std::span<const Vec2> P, std::span<const Vec2> Q, std::vector<Vec2>& out,
                 std::vector<Vec2>& scratch) {
  std::vector<int> none;  // never touched without labels, so never allocates
  clip_all<false>(P, Q, out, none, scratch, none);
}

Overlap overlap(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                const Vec2& Rj, double min_area, Scratch& s) {
  if (Pi.size() + Pj.size() <= kMaxStackVertices && Pi.size() >= 3 && Pj.size() >= 3)
    return overlap_from_edge(Pi, Pj, Ri, Rj, min_area, 0);
  return overlap_vectors(Pi, Pj, Ri, Rj, min_area, s);
}

namespace {
Overlap overlap_vectors(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                        const Vec2& Rj, double min_area, Scratch& s) {
  Overlap o;
  clip_all<true>(Pi, Pj, s.poly, s.edge, s.tmp, s.tmp_edge);
  if (s.poly.empty()) return o;
  const AreaCentroid mp = area_centroid(s.poly);
  o.area = mp.area;
  o.centroid = mp.centroid;
  if (!(mp.area >= min_area)) return o;
  o.valid = true;

  // Crossings: vertices whose incoming and outgoing edges lie on different polygons.
  const std::size_t m = s.poly.size();
  auto is_crossing = [&](std::size_t k) {
    return from_P(s.edge[(k + m - 1) % m]) != from_P(s.edge[k]);
  };
  int count = 0;
  double best = -1.0;
  for (std::size_t a = 0; a < m; ++a) {
    if (!is_crossing(a)) continue;
    ++count;
    for (std::size_t b = a + 1; b < m; ++b) {
      if (!is_crossing(b)) continue;
      const double d2 = (s.poly[b] - s.poly[a]).squaredNorm();
      if (d2 > best) {
        best = d2;
        o.s1 = s.poly[a];
        o.s2 = s.poly[b];
      }
    }
  }
  o.n_crossings = count;
  set_normal(o, best, mp.area, Rj - Ri);
  return o;
}
}  // namespace

Aabb bounding_box(std::span<const Vec2> poly) {
  Aabb b;
  if (poly.empty()) return b;
  b.lo = b.hi = poly[0];
  for (const Vec2& p : poly) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  return b;
}

double bounding_radius(std::span<const Vec2> poly, const Vec2& centre) {
  double r2 = 0.0;
  for (const Vec2& p : poly) r2 = std::max(r2, (p - centre).squaredNorm());
  return std::sqrt(r2);
}

}  // namespace crackle::geometry
