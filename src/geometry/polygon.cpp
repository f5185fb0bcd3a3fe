#include "geometry/polygon.hpp"

#include <cmath>

namespace crackle::geometry {

double signed_area(std::span<const Vec2> poly) {
  // Relative to the first vertex: the round-off then scales with the polygon's size, not
  // with its distance from the origin.
  const std::size_t n = poly.size();
  if (n < 3) return 0.0;
  double a = 0.0;
  for (std::size_t k = 1; k + 1 < n; ++k) a += cross(poly[k] - poly[0], poly[k + 1] - poly[0]);
  return 0.5 * a;
}

MassProperties mass_properties(std::span<const Vec2> poly) {
  MassProperties mp;
  const std::size_t n = poly.size();
  if (n < 3) return mp;
  // Shift by the first vertex first, so that the centroid is accurate far from the origin.
  const Vec2 o = poly[0];
  double a2 = 0.0;
  Vec2 s{0.0, 0.0};
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = poly[k] - o, q = poly[(k + 1) % n] - o;
    const double c = cross(p, q);
    a2 += c;
    s += (p + q) * c;
  }
  mp.area = 0.5 * a2;
  if (a2 == 0.0) {
    mp.centroid = o;
    return mp;
  }
  mp.centroid = o + s / (3.0 * a2);
  // Second pass, relative to the centroid (no cancellation).
  double j = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = poly[k] - mp.centroid, q = poly[(k + 1) % n] - mp.centroid;
    const double c = cross(p, q);
    j += c * (p.x() * p.x() + p.x() * q.x() + q.x() * q.x() + p.y() * p.y() + p.y() * q.y() +
              q.y() * q.y());
  }
  mp.polar_moment = j / 12.0;
  return mp;
}

bool is_convex_ccw(std::span<const Vec2> poly, double tol) {
  const std::size_t n = poly.size();
  if (n < 3) return false;
  if (signed_area(poly) <= 0.0) return false;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e1 = poly[(k + 1) % n] - poly[k];
    const Vec2 e2 = poly[(k + 2) % n] - poly[(k + 1) % n];
    if (cross(e1, e2) < -tol * e1.norm() * e2.norm()) return false;
  }
  return true;
}

void clip_halfplane(std::span<const Vec2> in, const Vec2& n, double c, std::vector<Vec2>& out) {
  out.clear();
  const std::size_t m = in.size();
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2& p = in[k];
    const Vec2& q = in[(k + 1) % m];
    const double dp = n.dot(p) - c, dq = n.dot(q) - c;
    if (dp <= 0.0) out.push_back(p);
    if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) {
      const double t = dp / (dp - dq);
      out.push_back(p + t * (q - p));
    }
  }
}

}  // namespace crackle::geometry
