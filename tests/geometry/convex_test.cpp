// Convex clipping and overlap geometry (src/geometry/convex.hpp, model-brief §4.1):
// areas against CGAL's exact Boolean intersection, the chord normal against the area
// gradient, and the rules for non-generic overlaps.
#include "geometry/convex.hpp"
#include "cgal_exact.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <numbers>
#include <random>
#include <vector>

namespace {

using namespace crackle::geometry;
using Poly = std::vector<Vec2>;
constexpr double pi = std::numbers::pi;

std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// Strictly convex CCW polygon: sorted angles (min gap 0.15 rad) on a rotated ellipse.
Poly random_convex(std::mt19937_64& rng, const Vec2& centre) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 3 + static_cast<int>(u(rng) * 7.0);
  std::vector<double> ang;
  while (static_cast<int>(ang.size()) < n) {
    const double a = 2.0 * pi * u(rng);
    bool ok = true;
    for (double b : ang) {
      const double d = std::abs(a - b);
      ok = ok && std::min(d, 2.0 * pi - d) > 0.15;
    }
    if (ok) ang.push_back(a);
  }
  std::sort(ang.begin(), ang.end());
  const double ax = 0.3 + 0.4 * u(rng), ay = 0.3 + 0.4 * u(rng), rot = 2.0 * pi * u(rng);
  const Eigen::Rotation2Dd R(rot);
  Poly p;
  for (double a : ang) p.push_back(centre + R * Vec2(ax * std::cos(a), ay * std::sin(a)));
  return p;
}

Vec2 centroid(const Poly& p) { return mass_properties(p).centroid; }

double clipped_area(const Poly& P, const Poly& Q) {
  std::vector<Vec2> out, tmp;
  clip_convex(P, Q, out, tmp);
  // mass_properties shifts to the first vertex; the plain shoelace of signed_area() loses
  // ~eps |x|² at coordinates far from the origin, which is more than this test allows.
  return out.size() < 3 ? 0.0 : mass_properties(out).area;
}

double exact_area(const std::vector<Vec2>& P, const std::vector<Vec2>& Q) { return crackle::test::exact_intersection_area(P, Q); }

// The pairs of the comparison: generic, shared edge (the two halves of a polygon cut by a
// line, as Voronoi neighbours) exact and slightly pushed together, vertex on edge,
// identical, nested (both ways).
enum class Case { generic, shared_edge, shared_edge_pushed, vertex_on_edge, identical, nested };

bool make_pair(Case c, std::mt19937_64& rng, Poly& P, Poly& Q) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec2 o(10.0 * u(rng), 10.0 * u(rng));  // away from the origin, as in a specimen
  P = random_convex(rng, o);
  switch (c) {
    case Case::generic:
      Q = random_convex(rng, o + Vec2(0.6 * u(rng), 0.6 * u(rng)));
      return true;
    case Case::shared_edge:
    case Case::shared_edge_pushed: {
      const Poly whole = P;
      const Vec2 n = Vec2(u(rng), u(rng)).normalized();
      const double cut = n.dot(centroid(whole)) + 0.1 * u(rng);
      clip_halfplane(whole, n, cut, P);
      clip_halfplane(whole, -n, -cut, Q);
      if (P.size() < 3 || Q.size() < 3) return false;
      if (c == Case::shared_edge_pushed) {
        const Vec2 d = -n * 0.05 * std::abs(u(rng)) + Vec2(u(rng), u(rng)) * 1e-3;
        for (Vec2& v : Q) v += d;
      }
      return true;
    }
    case Case::vertex_on_edge: {
      Q = random_convex(rng, o);
      const std::size_t k = static_cast<std::size_t>(std::abs(u(rng)) * 0.999 * double(P.size()));
      const Vec2 on = P[k] + (0.5 + 0.45 * u(rng)) * (P[(k + 1) % P.size()] - P[k]);
      const Vec2 d = on - Q[0];
      for (Vec2& v : Q) v += d;
      return true;
    }
    case Case::identical:
      Q = P;
      return true;
    case Case::nested: {
      const Vec2 c0 = centroid(P);
      const double s = 0.3 + 0.3 * (1.0 + u(rng));
      Q = P;
      for (Vec2& v : Q) v = c0 + s * (v - c0);
      if (u(rng) > 0.0) std::swap(P, Q);
      return true;
    }
  }
  return false;
}

TEST(ConvexClip, AreaMatchesCgalExactIntersection) {
  std::mt19937_64 rng(2024);
  const Case cases[] = {Case::generic,        Case::shared_edge, Case::shared_edge_pushed,
                        Case::vertex_on_edge, Case::identical,   Case::nested};
  int tested = 0;
  double worst_rel = 0.0, worst_abs = 0.0;
  for (Case c : cases) {
    for (int n = 0; n < 2000; ++n) {
      Poly P, Q;
      if (!make_pair(c, rng, P, Q)) continue;
      ++tested;
      const double a = clipped_area(P, Q), ex = exact_area(P, Q);
      const double err = std::abs(a - ex);
      if (ex > 1e-2) {
        worst_rel = std::max(worst_rel, err / ex);
      } else {
        worst_abs = std::max(worst_abs, err);
      }
      ASSERT_LE(err, std::max(1e-12 * ex, 1e-14))
          << "case " << static_cast<int>(c) << " pair " << n << " area " << a << " exact " << ex;
      if (c == Case::identical) {
        ASSERT_EQ(a, mass_properties(P).area);  // nothing is cut
      }
    }
  }
  EXPECT_GE(tested, 10000);
  RecordProperty("worst_relative", fmt_g(worst_rel));
  RecordProperty("worst_absolute", fmt_g(worst_abs));
}

TEST(ConvexClip, OutputIsCcwConvexAndDoesNotAllocate) {
  std::mt19937_64 rng(5);
  std::vector<Vec2> out, tmp;
  out.reserve(64);
  tmp.reserve(64);
  const Vec2* po = out.data();
  const Vec2* pt = tmp.data();
  int nonempty = 0;
  for (int n = 0; n < 2000; ++n) {
    const Poly P = random_convex(rng, Vec2(0, 0));
    const Poly Q = random_convex(rng, Vec2(0.5, 0.3));
    clip_convex(P, Q, out, tmp);
    // The two buffers are swapped internally; together they keep the same storage.
    ASSERT_TRUE((out.data() == po && tmp.data() == pt) || (out.data() == pt && tmp.data() == po));
    if (out.size() >= 3 && signed_area(out) > 1e-6) {
      ++nonempty;
      ASSERT_TRUE(is_convex_ccw(out, 1e-9));
    }
  }
  EXPECT_GT(nonempty, 500);
}

// Distance from x to the boundary of a polygon.
double boundary_distance(const Poly& p, const Vec2& x) {
  double d = 1e300;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec2 a = p[k], b = p[(k + 1) % p.size()];
    const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    d = std::min(d, (a + t * (b - a) - x).norm());
  }
  return d;
}

// For two convex polygons with one chord, dA/dδ for a translation δ of P_j is -|s2 - s1| n:
// the boundary of O that moves with P_j sweeps the chord's projection. The magnitude and the
// direction ⟂ chord hold for every two-crossing overlap. The sign rule n·(R_j - R_i) > 0
// (model-brief §4.1 item 3) agrees with -∇A for the shallow overlaps of a simulation
// (A < 20 % of the smaller polygon, §4.1 item 5) but can invert for deep ones, where a polygon
// sits mostly inside the other: those are counted, not required.
TEST(Overlap, AreaGradientIsMinusChordTimesNormal) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scratch s;
  s.reserve(32);
  int generic = 0, n_shallow = 0, inverted_deep = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec2 o(5.0 * u(rng), 5.0 * u(rng));
    const Poly Pi = random_convex(rng, o);
    const Poly Pj = random_convex(rng, o + 0.6 * Vec2(u(rng), u(rng)));
    const Vec2 Ri = centroid(Pi), Rj = centroid(Pj);
    const Overlap ov = overlap(Pi, Pj, Ri, Rj, 1e-10, s);
    if (!ov.valid || ov.n_crossings != 2) continue;
    ++generic;
    EXPECT_NEAR(std::abs(ov.area - exact_area(Pi, Pj)), 0.0, 1e-12);
    ASSERT_LT(boundary_distance(Pi, ov.s1), 1e-12);
    ASSERT_LT(boundary_distance(Pj, ov.s1), 1e-12);
    ASSERT_LT(boundary_distance(Pi, ov.s2), 1e-12);
    ASSERT_LT(boundary_distance(Pj, ov.s2), 1e-12);
    ASSERT_GT(ov.normal.dot(Rj - Ri), 0.0);
    const double h = 1e-6;
    Vec2 grad;
    for (int k = 0; k < 2; ++k) {
      Poly Pp = Pj, Pm = Pj;
      for (Vec2& v : Pp) v[k] += h;
      for (Vec2& v : Pm) v[k] -= h;
      grad[k] = (clipped_area(Pi, Pp) - clipped_area(Pi, Pm)) / (2.0 * h);
    }
    const double L = (ov.s2 - ov.s1).norm();
    ASSERT_LT(std::abs(grad.norm() - L), 1e-6 * L) << "pair " << n;
    ASSERT_LT(std::abs(grad.dot(ov.s2 - ov.s1)), 1e-6 * L * L) << "pair " << n;
    const double shallow = 0.2 * std::min(signed_area(Pi), signed_area(Pj));
    if (ov.area < shallow) {
      ++n_shallow;
      ASSERT_LT((grad + L * ov.normal).norm(), 1e-6 * L) << "pair " << n;
    } else if (grad.dot(ov.normal) > 0.0) {
      ++inverted_deep;
    }
  }
  EXPECT_GT(generic, 1000);
  EXPECT_GT(n_shallow, 500);
  RecordProperty("deep_overlaps_with_inverted_normal", inverted_deep);
}

TEST(Overlap, NonGenericRules) {
  Scratch s;
  const Poly sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  auto shifted = [](Poly p, const Vec2& d) {
    for (Vec2& v : p) v += d;
    return p;
  };
  // Exactly shared edge: A = 0 is no contact.
  Overlap o = overlap(sq, shifted(sq, {1, 0}), {0.5, 0.5}, {1.5, 0.5}, 1e-10, s);
  EXPECT_FALSE(o.valid);
  // Collinear top and bottom edges: the chord is vertical.
  o = overlap(sq, shifted(sq, {0.9, 0}), {0.5, 0.5}, {1.4, 0.5}, 1e-10, s);
  ASSERT_TRUE(o.valid);
  EXPECT_EQ(o.n_crossings, 2);
  EXPECT_NEAR(o.area, 0.1, 1e-15);
  EXPECT_NEAR((o.normal - Vec2(1, 0)).norm(), 0.0, 1e-14);
  // Vertex of one square on the edge line of the other.
  const Poly small = {{0.5, 0.25}, {1.5, 0.25}, {1.5, 0.75}, {0.5, 0.75}};
  o = overlap(sq, small, {0.5, 0.5}, {1.0, 0.5}, 1e-10, s);
  EXPECT_EQ(o.n_crossings, 2);
  EXPECT_NEAR((o.s2 - o.s1).norm(), 0.5, 1e-15);
  EXPECT_NEAR((o.normal - Vec2(1, 0)).norm(), 0.0, 1e-14);
  // Vertices of P_i exactly on the edge line of P_j with the next vertex outside: the edge
  // leaving such a vertex lies on ∂P_j, so both on-line vertices are crossings.
  const Poly diamond_i = {{0.5, 0}, {1, 0.5}, {0.5, 1}, {0, 0.5}};
  const Poly below = {{-1, -1}, {2, -1}, {2, 0.5}, {-1, 0.5}};
  o = overlap(diamond_i, below, {0.5, 0.5}, {0.5, -0.25}, 1e-10, s);
  ASSERT_TRUE(o.valid);
  EXPECT_EQ(o.n_crossings, 2);
  EXPECT_NEAR(o.area, 0.25, 1e-15);
  EXPECT_NEAR((o.s2 - o.s1).norm(), 1.0, 1e-15);
  EXPECT_NEAR((o.normal - Vec2(0, -1)).norm(), 0.0, 1e-15);
  // The same with the roles exchanged (P_j's vertices on P_i's edge line).
  o = overlap(below, diamond_i, {0.5, -0.25}, {0.5, 0.5}, 1e-10, s);
  EXPECT_EQ(o.n_crossings, 2);
  EXPECT_NEAR((o.normal - Vec2(0, 1)).norm(), 0.0, 1e-15);
  // Nested: no crossing, normal along the line of centres.
  const Poly inner = {{0.4, 0.4}, {0.6, 0.4}, {0.6, 0.6}, {0.4, 0.6}};
  o = overlap(sq, inner, {0.5, 0.5}, {0.5, 0.8}, 1e-10, s);
  ASSERT_TRUE(o.valid);
  EXPECT_EQ(o.n_crossings, 0);
  EXPECT_NEAR((o.normal - Vec2(0, 1)).norm(), 0.0, 1e-15);
  // Square and the same square turned by 45°: an octagon with 8 crossings; the farthest
  // pair is a diameter of the octagon.
  Poly diamond;
  const Eigen::Rotation2Dd R(pi / 4);
  for (const Vec2& v : sq) diamond.push_back(Vec2(0.5, 0.5) + R * (v - Vec2(0.5, 0.5)));
  o = overlap(sq, diamond, {0.5, 0.5}, {0.5, 0.5 + 1e-3}, 1e-10, s);
  ASSERT_TRUE(o.valid);
  EXPECT_EQ(o.n_crossings, 8);
  const double diam = (o.s2 - o.s1).norm();
  EXPECT_NEAR(diam, std::sqrt(1.0 + std::pow(std::sqrt(2.0) - 1.0, 2)), 1e-12);
  EXPECT_GT(o.normal.dot(Vec2(0, 1)), 0.0);
}

TEST(Overlap, EarlyOutsAreConservative) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scratch s;
  for (int n = 0; n < 3000; ++n) {
    const Poly Pi = random_convex(rng, Vec2(0, 0));
    const Poly Pj = random_convex(rng, 1.5 * Vec2(u(rng), u(rng)));
    const Vec2 Ri = centroid(Pi), Rj = centroid(Pj);
    const double a = clipped_area(Pi, Pj);
    if (a > 0.0) {
      ASSERT_TRUE(boxes_overlap(bounding_box(Pi), bounding_box(Pj)));
      ASSERT_TRUE(circles_overlap(Ri, bounding_radius(Pi, Ri), Rj, bounding_radius(Pj, Rj)));
    }
  }
  const Poly sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Poly far = {{3, 0}, {4, 0}, {4, 1}, {3, 1}};
  EXPECT_FALSE(boxes_overlap(bounding_box(sq), bounding_box(far)));
}

// Distance between two disjoint convex polygons: the smallest vertex–segment distance, both ways.
double polygon_distance(const Poly& P, const Poly& Q) {
  auto seg = [](const Vec2& x, const Vec2& a, const Vec2& b) {
    const Vec2 e = b - a;
    const double t = std::clamp((x - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    return (x - (a + t * e)).norm();
  };
  double d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const Poly& A = pass == 0 ? P : Q;
    const Poly& B = pass == 0 ? Q : P;
    for (std::size_t k = 0; k < A.size(); ++k)
      for (const Vec2& v : B) d = std::min(d, seg(v, A[k], A[(k + 1) % A.size()]));
  }
  return d;
}

// The neighbour list keeps a pair only when separation_gap ≤ skin: a positive gap must never
// exceed the true distance (or a contact could be missed), overlapping pairs have no positive gap,
// and the bound is tight when an edge faces a vertex.
TEST(Overlap, SeparationGapIsALowerBoundOfTheDistance) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int separated = 0, overlapping = 0;
  double worst_ratio = 1.0;
  for (int n = 0; n < 20000; ++n) {
    const Poly Pi = random_convex(rng, Vec2(0, 0));
    const Poly Pj = random_convex(rng, 2.0 * Vec2(u(rng), u(rng)));
    const double gap = separation_gap(Pi, Pj);
    if (find_separating_edge(Pi, Pj) < 0) {
      ++overlapping;
      ASSERT_LE(gap, 1e-12) << "pair " << n;
      continue;
    }
    ++separated;
    const double d = polygon_distance(Pi, Pj);
    ASSERT_LE(gap, d + 1e-12) << "pair " << n;
    ASSERT_GE(gap, -1e-12) << "pair " << n;
    if (d > 1e-3) worst_ratio = std::min(worst_ratio, gap / d);
  }
  EXPECT_GT(separated, 5000);
  EXPECT_GT(overlapping, 2000);
  // Vertex facing vertex, the bound is d·cos of the angle between their join and the nearest edge
  // normal, so it can be loose for sharp vertices, but it never vanishes for separated polygons.
  EXPECT_GT(worst_ratio, 0.0);
  const Poly sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Poly right = {{1.25, 0.5}, {2, 0}, {2, 1}};  // its vertex faces sq's right edge
  EXPECT_NEAR(separation_gap(sq, right), 0.25, 1e-15);
  EXPECT_NEAR(separation_gap(right, sq), 0.25, 1e-15);
  const Poly diag = {{2, 2}, {3, 2}, {3, 3}, {2, 3}};  // corner to corner: the gap is the axis gap
  EXPECT_NEAR(separation_gap(sq, diag), 1.0, 1e-15);
  EXPECT_LE(separation_gap(sq, sq), 0.0);
}


// Chain indices are one byte each: the largest polygons they hold wrap correctly, and larger
// ones are refused (the World then gives the pair no certificate: the general clipper).
TEST(ChainIndex, WrapsAtTheLastVertexAndRefusesMoreThan256) {
  SharedEdgeCert cert;
  cert.i0 = 255;
  cert.j0 = 0;
  const ChainIndex c = chain_index(cert, 256, 3);
  const int a[4] = {c.a[0], c.a[1], c.a[2], c.a[3]}, b[4] = {c.b[0], c.b[1], c.b[2], c.b[3]};
  EXPECT_EQ(a[0], 254);
  EXPECT_EQ(a[1], 255);
  EXPECT_EQ(a[2], 0);
  EXPECT_EQ(a[3], 1);
  EXPECT_EQ(b[0], 2);  // a triangle: j_prev = j_next
  EXPECT_EQ(b[1], 0);
  EXPECT_EQ(b[2], 1);
  EXPECT_EQ(b[3], 2);
  EXPECT_THROW((void)chain_index(cert, 257, 3), std::length_error);
  EXPECT_THROW((void)chain_index(SharedEdgeCert{0, 0, 1.0, 0.0, 0.0}, 4, 300), std::length_error);
}

}  // namespace
