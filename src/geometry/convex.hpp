// Convex polygon intersection and the overlap geometry of a polygon contact.
//
// Conventions: vertices counter-clockwise (CCW), no repeated closing vertex (polygon.hpp).
// Source of the contact geometry: model-brief §4.1 and the rules of §11 item 23.
#pragma once

#include "geometry/polygon.hpp"

#include <span>
#include <vector>

namespace crackle::geometry {

/// O = P ∩ Q for two CCW convex polygons, by Sutherland–Hodgman clipping of P against the
/// half-plane to the left of each edge of Q. `out` receives O (CCW, possibly empty or
/// degenerate); `scratch` is the ping-pong buffer. Neither allocates once both have capacity
/// |P| + |Q|.
void clip_convex(std::span<const Vec2> P, std::span<const Vec2> Q, std::vector<Vec2>& out,
                 std::vector<Vec2>& scratch);

/// Reusable buffers for overlap(): polygons and, per vertex, the origin of the edge that
/// leaves it (an edge of P_i or of P_j). Keep one per thread.
struct Scratch {
  std::vector<Vec2> poly, tmp;
  std::vector<int> edge, tmp_edge;
  void reserve(std::size_t n) {
    poly.reserve(n);
    tmp.reserve(n);
    edge.reserve(n);
    tmp_edge.reserve(n);
  }
};

/// Contact geometry of two overlapping polygons (model-brief §4.1).
struct Overlap {
  double area = 0.0;        ///< A = area(P_i ∩ P_j)
  Vec2 centroid{0.0, 0.0};  ///< c_O, point of application of the contact force
  Vec2 normal{0.0, 0.0};    ///< unit n ⟂ (s2 - s1), n·(R_j - R_i) > 0
  Vec2 s1{0.0, 0.0}, s2{0.0, 0.0};  ///< boundary crossings spanning the chord
  int n_crossings = 0;      ///< crossing vertices of O: 2 generic, else see overlap()
  bool valid = false;       ///< false: no contact (A < min_area)
};

/// Overlap polygon O = P_i ∩ P_j, its area, centroid, chord and normal.
///
/// The crossings s1, s2 are found topologically, not from coordinates: the clipper tags each
/// edge of O with the polygon whose boundary it lies on, and a vertex of O is a crossing when
/// its incoming and outgoing edges come from different polygons.
///
/// Rules for the non-generic cases (model-brief §4.1 items 5–6, §11 item 23):
///  - A < min_area: no contact, valid = false (bonded neighbours start with an exactly shared
///    edge, A = 0; round-off slivers must not produce random normals).
///  - n_crossings > 2 (deep or odd overlaps): s1, s2 = the pair of crossings farthest apart.
///  - n_crossings < 2 (one polygon nested in the other, or a vertex-touching degeneracy):
///    n = unit(R_j - R_i) and s1 = s2 = c_O. A chord shorter than 1e-9 sqrt(A) (coincident
///    crossings) is treated the same way and reported as n_crossings = 1.
/// So n_crossings != 2 flags every case the caller may want to log.
Overlap overlap(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                const Vec2& Rj, double min_area, Scratch& scratch);

/// Axis-aligned bounding box, the cheap early-out before clipping.
struct Aabb {
  Vec2 lo{0.0, 0.0}, hi{0.0, 0.0};
};

Aabb bounding_box(std::span<const Vec2> poly);

/// True when the closed boxes intersect (touching counts: the clipper decides then).
inline bool boxes_overlap(const Aabb& a, const Aabb& b) {
  return a.lo.x() <= b.hi.x() && b.lo.x() <= a.hi.x() && a.lo.y() <= b.hi.y() &&
         b.lo.y() <= a.hi.y();
}

/// Radius of the smallest circle about `centre` containing the polygon.
double bounding_radius(std::span<const Vec2> poly, const Vec2& centre);

/// Bounding-circle early-out: false means the polygons cannot overlap.
inline bool circles_overlap(const Vec2& ci, double ri, const Vec2& cj, double rj) {
  const double r = ri + rj;
  return (cj - ci).squaredNorm() <= r * r;
}

}  // namespace crackle::geometry
