#include "geometry/convex.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace

void clip_convex(std::span<const Vec2> P, std::span<const Vec2> Q, std::vector<Vec2>& out,
                 std::vector<Vec2>& scratch) {
  std::vector<int> none;  // never touched without labels, so never allocates
  clip_all<false>(P, Q, out, none, scratch, none);
}

Overlap overlap(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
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
  const Vec2 dij = Rj - Ri;
  if (count >= 2 && best > 1e-18 * mp.area) {
    const Vec2 chord = o.s2 - o.s1;
    o.normal = Vec2(chord.y(), -chord.x()) / std::sqrt(best);
    if (o.normal.dot(dij) < 0.0) o.normal = -o.normal;
  } else {
    // Fallback (nested polygon or degenerate chord): the line of centres.
    if (count >= 2) o.n_crossings = 1;
    o.s1 = o.s2 = o.centroid;
    const double d = dij.norm();
    o.normal = d > 0.0 ? Vec2(dij / d) : Vec2(1.0, 0.0);
  }
  return o;
}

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
