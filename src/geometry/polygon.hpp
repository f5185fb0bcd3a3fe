// Polygon geometry: mass properties and convex clipping primitives.
//
// Conventions: vertices counter-clockwise (CCW), no repeated closing vertex.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace crackle::geometry {

using Vec2 = Eigen::Vector2d;

/// 2D cross product a x b (z component).
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Area, centroid and polar second moment of a uniform polygon of unit areal density.
struct MassProperties {
  double area = 0.0;         ///< signed area, > 0 for CCW
  Vec2 centroid{0.0, 0.0};   ///< centre of mass
  double polar_moment = 0.0; ///< ∫ |x - centroid|² dA (multiply by ρ t for the moment of inertia)
};

/// Mass properties by the triangle decomposition (model-brief §2.2):
///   c_k = x_k y_{k+1} - x_{k+1} y_k,  A = ½ Σ c_k,  X = Σ (x_k + x_{k+1}) c_k / (6A),
///   J_O = (1/12) Σ c_k (x_k² + x_k x_{k+1} + x_{k+1}² + y_k² + y_k y_{k+1} + y_{k+1}²).
/// The polar moment is evaluated with vertices taken relative to the centroid, which avoids
/// the cancellation of J_O - A |X|² for polygons far from the origin.
MassProperties mass_properties(std::span<const Vec2> poly);

/// Signed area only.
double signed_area(std::span<const Vec2> poly);

/// True when the polygon is strictly convex and counter-clockwise (collinear vertices allowed
/// up to `tol` in the cross product relative to edge lengths).
bool is_convex_ccw(std::span<const Vec2> poly, double tol = 1e-12);

/// Clip a convex polygon by the half-plane { x : n·x <= c }. Output is CCW if input is.
void clip_halfplane(std::span<const Vec2> in, const Vec2& n, double c, std::vector<Vec2>& out);

}  // namespace crackle::geometry
