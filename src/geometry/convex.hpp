// Convex polygon intersection and the overlap geometry of a polygon contact.
//
// Conventions: vertices counter-clockwise (CCW), no repeated closing vertex (polygon.hpp).
// Source of the contact geometry: model-brief §4.1 and the rules of §11 item 23.
#pragma once

#include "geometry/polygon.hpp"

#include <cstdint>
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

/// Largest |P_i| + |P_j| that overlap_from_edge() handles in its fixed stack buffers (a convex
/// n-gon clipped by m half-planes has at most n + m vertices); larger pairs take the
/// allocating path of overlap().
inline constexpr std::size_t kMaxStackVertices = 64;

/// overlap() without heap buffers, clipping P_i by the edges of P_j in the cyclic order
/// first_edge, first_edge + 1, … (edge k runs from Pj[k] to Pj[k + 1]). The overlap polygon is
/// the same set whatever the order; only the round-off of its vertices (hence of A and c_O, at
/// the level of the machine epsilon of the coordinates) depends on it. Starting with the edge
/// that cuts most — for bonded neighbours, P_j's side of the shared edge — leaves a small
/// polygon for the remaining steps. A clip step whose half-plane contains the whole current
/// polygon leaves it unchanged and is skipped.
Overlap overlap_from_edge(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                          const Vec2& Rj, double min_area, std::size_t first_edge);

/// Two tessellation neighbours i and j that shared an edge at rest: the edge runs from vertex
/// i0 to i0 + 1 of P_i (CCW in i) and from j0 to j0 + 1 of P_j (CCW in j, so the opposite way).
/// The bounds below certify, from the rest shapes alone, which vertices can cross the other
/// polygon's shared-edge line while the relative rotation Δ = φ_i - φ_j stays small
/// (derivation at shared_edge_certificate in convex.cpp).
struct SharedEdgeCert {
  std::int32_t i0 = -1, j0 = -1;  ///< -1: no certificate (the generic path is used)
  double kappa = -1.0;            ///< the bounds hold while |Δ| ≤ kappa [rad]
  double margin_i = 0.0;          ///< d_j(P_i[i0]) < margin_i: only i0, i0 + 1 of P_i can lie inside j's line
  double margin_j = 0.0;          ///< d_i(P_j[j0]) < margin_j: only j0, j0 + 1 of P_j can lie inside i's line
};

/// The certificate of two neighbours from their rest vertices (any common frame, φ = 0).
SharedEdgeCert shared_edge_certificate(std::span<const Vec2> Pi_rest, std::span<const Vec2> Pj_rest,
                                       std::int32_t i0, std::int32_t j0);

enum class NeighbourResult {
  separated,  ///< zero overlap, certified
  computed,   ///< `out` holds the overlap (valid or not, as overlap() would decide)
  generic,    ///< the certificate does not apply now: use overlap_from_edge(..., j0)
};

/// The vertex indices of the two three-edge chains around a certified shared edge: P_i's
/// a[0] → a[1] → a[2] → a[3] (i_prev, i0, i1, i_next; i_next = i_prev for a triangle) and P_j's
/// b[0] → … → b[3] (j_prev, j0, j1, j_next). They depend only on the certificate and the polygons'
/// vertex counts, so a pair list can keep them (8 bytes: polygons of at most kMaxChainVertices
/// vertices; chain_index throws std::length_error for larger ones).
struct ChainIndex {
  std::uint8_t a[4], b[4];
};
inline constexpr std::size_t kMaxChainVertices = 256;
ChainIndex chain_index(const SharedEdgeCert& cert, std::size_t ni, std::size_t nj);

/// Overlap of two neighbours near their rest configuration, in O(1): when the certificate
/// holds, O = P_i ∩ P_j is the intersection of the six half-planes of the two shared-edge
/// lines and the four edges adjacent to them, so only the chain around the shared edge of
/// P_i is clipped, by the shared edge of P_j and its two neighbours. The vertices of O are
/// those overlap_from_edge(Pi, Pj, ..., j0) computes (same operands, same order), so the
/// two agree to the round-off of the area and centroid sums.
NeighbourResult neighbour_overlap(std::span<const Vec2> Pi, std::span<const Vec2> Pj, const Vec2& Ri,
                                  const Vec2& Rj, double delta_phi, const SharedEdgeCert& cert,
                                  double min_area, Overlap& out);

/// True when every vertex of Q lies on the closed outer side of the line of edge k of the CCW
/// convex polygon P (from P[k] to P[k + 1]): that line separates P and Q, touching included,
/// so their overlap area is zero. The cheap test of a cached separating edge.
inline bool edge_separates(std::span<const Vec2> P, std::size_t k, std::span<const Vec2> Q) {
  const Vec2& a = P[k];
  const Vec2& b = P[k + 1 == P.size() ? 0 : k + 1];
  const double ex = b.x() - a.x(), ey = b.y() - a.y();
  for (const Vec2& v : Q)
    if (ex * (v.y() - a.y()) - ey * (v.x() - a.x()) > 0.0) return false;
  return true;
}

/// A separating edge line of two convex CCW polygons (separating axis theorem restricted to
/// edge normals, which suffices for polygons): k < |Pi| names edge k of Pi, |Pi| + k edge k of
/// Pj; -1 when none separates, i.e. when the interiors overlap (for convex polygons with
/// disjoint interiors some edge line of one of them separates them).
int find_separating_edge(std::span<const Vec2> Pi, std::span<const Vec2> Pj);

/// The widest gap between two convex CCW polygons along an edge normal of either: the largest,
/// over the edges of both, of the smallest outward distance of the other polygon's vertices from
/// the edge's line. A positive value is a lower bound of the distance between the polygons (equal
/// to it when their closest points are a vertex and an edge); zero or negative when no edge line
/// separates them, i.e. when they touch or overlap.
double separation_gap(std::span<const Vec2> Pi, std::span<const Vec2> Pj);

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
