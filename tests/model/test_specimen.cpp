// The tessellated specimen: geometry invariants, the beam density across a line, N for the
// paper-size scenes, and the Weibull thresholds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <map>

#include "model/build.hpp"
#include "scene/scene.hpp"

using namespace crackle;
using geometry::Vec2;

namespace {
scene::SceneDef small_scene(const std::string& lattice = "vectorizable", std::int64_t seed = 3) {
  return scene::parse_scene("", "test", {"specimen.length=30", "specimen.height=12",
                                         "specimen.lattice=" + lattice,
                                         "specimen.seed=" + std::to_string(seed)});
}
bool inside(const std::vector<Vec2>& poly, const Vec2& p) {
  for (std::size_t k = 0; k < poly.size(); ++k)
    if (geometry::cross(poly[(k + 1) % poly.size()] - poly[k], p - poly[k]) < -1e-12) return false;
  return true;
}
}  // namespace

class Tessellation : public ::testing::TestWithParam<std::string> {};

TEST_P(Tessellation, Invariants) {
  const auto def = small_scene(GetParam());
  const auto sp = model::build_specimen(def);
  ASSERT_GT(sp.grains.size(), 300u);
  double area = 0.0;
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    const auto poly = sp.initial_polygon(g);
    EXPECT_TRUE(geometry::is_convex_ccw(poly, 1e-9)) << "grain " << g;
    EXPECT_TRUE(inside(poly, sp.grains[g].seed)) << "seed outside its cell, grain " << g;
    area += sp.grains[g].area;
    // Vertices are stored relative to the centroid: their area-weighted mean is zero.
    EXPECT_NEAR(geometry::mass_properties(sp.local_vertices(g)).centroid.norm(), 0.0, 1e-12);
  }
  EXPECT_NEAR(area / (sp.length * sp.height), 1.0, 1e-9);

  // Neighbour graph symmetric (each beam i<j unique) and shared edges match on both sides.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> seen;
  for (const auto& b : sp.beams) {
    ASSERT_LT(b.i, b.j);
    EXPECT_EQ(++seen[std::make_pair(b.i, b.j)], 1);
    EXPECT_GT(b.width, def.specimen.min_edge);
    EXPECT_NEAR(b.area, b.width * sp.thickness, 1e-15);
    EXPECT_NEAR(b.second_moment, sp.thickness * std::pow(b.width, 3) / 12, 1e-15);
    EXPECT_NEAR(b.l0, (sp.grains[b.j].centroid - sp.grains[b.i].centroid).norm(), 1e-14);
    for (const auto g : {b.i, b.j}) {
      // Both end points of the shared edge are vertices of both cells.
      const auto poly = sp.initial_polygon(g);
      for (const Vec2& e : {b.edge_a, b.edge_b}) {
        const bool hit = std::any_of(poly.begin(), poly.end(),
                                     [&](const Vec2& v) { return (v - e).norm() < 1e-9; });
        EXPECT_TRUE(hit) << "edge end not a vertex of grain " << g;
      }
    }
  }
  // Every grain bonded to at least one neighbour.
  std::vector<int> deg(sp.grains.size(), 0);
  for (const auto& b : sp.beams) ++deg[b.i], ++deg[b.j];
  EXPECT_EQ(*std::min_element(deg.begin(), deg.end()) > 0, true);
}

INSTANTIATE_TEST_SUITE_P(Lattices, Tessellation, ::testing::Values("vectorizable", "poisson"));

TEST(Specimen, SameSeedSameSpecimen) {
  const auto a = model::build_specimen(small_scene("vectorizable", 11));
  const auto b = model::build_specimen(small_scene("vectorizable", 11));
  const auto c = model::build_specimen(small_scene("vectorizable", 12));
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t k = 0; k < a.vertices.size(); ++k) EXPECT_EQ(a.vertices[k], b.vertices[k]);
  EXPECT_NE(a.grains[5].centroid, c.grains[5].centroid);
}

TEST(Specimen, BeamsPerLengthAcrossALine) {
  // model-brief §8.3: ≈ 2.15 beams per unit length cross a straight line (range 2.05–2.3
  // over trials). Average over 4 seeds of a 40×40 bar: the per-seed scatter of a count of
  // ~86 is ≈ √86/40 ≈ 0.23/l_p, so the 4-seed mean is known to ±0.12 (1σ); allow 2.15 ± 0.25.
  double sum = 0.0;
  for (int s = 1; s <= 4; ++s) {
    auto def = scene::parse_scene("", "t", {"specimen.length=40", "specimen.height=40",
                                            "specimen.seed=" + std::to_string(s)});
    const auto sp = model::build_specimen(def);
    sum += static_cast<double>(sp.breakable.size()) / sp.height;
  }
  EXPECT_NEAR(sum / 4, 2.15, 0.25);
}

TEST(Specimen, PaperScenesGiveNear200) {
  for (const char* f : {"three_point_bending_stretching.toml", "three_point_bending_bending.toml"}) {
    const auto def = scene::load_scene(std::string(CRACKLE_SOURCE_DIR) + "/scenes/" + f);
    const auto sp = model::build_specimen(def);
    EXPECT_NEAR(static_cast<double>(sp.breakable.size()), 200.0, 10.0) << f;
    // The weak line is sorted bottom to top.
    for (std::size_t k = 1; k < sp.breakable.size(); ++k)
      EXPECT_LE(sp.beams[sp.breakable[k - 1]].y_weak, sp.beams[sp.breakable[k]].y_weak);
  }
}

TEST(Specimen, ThresholdSeedIndependentOfStructure) {
  auto a = small_scene();
  auto b = small_scene();
  b.breaking.seed = 99;
  b.breaking.m = 10;
  const auto sa = model::build_specimen(a), sb = model::build_specimen(b);
  ASSERT_EQ(sa.beams.size(), sb.beams.size());
  for (std::size_t k = 0; k < sa.beams.size(); ++k) EXPECT_EQ(sa.beams[k].l0, sb.beams[k].l0);
  EXPECT_NE(sa.beams[sa.breakable[0]].eps_th, sb.beams[sb.breakable[0]].eps_th);
}

TEST(Specimen, NoDisorderPutsEveryThresholdAtTheWeibullMean) {
  // breaking.disorder = "none": the control of the statistics checks. The mean of Weibull(λ, m)
  // is λ Γ(1 + 1/m); m = 2: Γ(1.5) = √π / 2. The sample mean of the drawn thresholds of the same
  // bar is that mean within its standard error (≈ 0.52 λ / √N for m = 2), which checks both sides.
  auto a = small_scene();
  a.breaking.m = 2.0;
  auto b = a;
  b.breaking.disorder = "none";
  const auto sa = model::build_specimen(a), sb = model::build_specimen(b);
  const double mean_eps = a.breaking.lambda_eps * std::sqrt(std::numbers::pi) / 2.0;
  double sum = 0.0;
  for (const auto k : sb.breakable) {
    EXPECT_DOUBLE_EQ(sb.beams[k].eps_th, mean_eps);
    EXPECT_DOUBLE_EQ(sb.beams[k].theta_th, a.breaking.lambda_theta * std::numbers::pi / 180.0 * std::sqrt(std::numbers::pi) / 2.0);
  }
  for (const auto k : sa.breakable) sum += sa.beams[k].eps_th;
  const double n = static_cast<double>(sa.breakable.size());
  ASSERT_GT(n, 10.0);
  EXPECT_NEAR(sum / n, mean_eps, 3.0 * 0.523 * a.breaking.lambda_eps / std::sqrt(n));
}

namespace {
/// Kolmogorov–Smirnov statistic of a sample against the Weibull CDF 1 - exp(-(x/λ)^m).
double ks_weibull(std::vector<double> x, double lambda, double m) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double F = 1.0 - std::exp(-std::pow(x[k] / lambda, m));
    d = std::max({d, F - static_cast<double>(k) / n, static_cast<double>(k + 1) / n - F});
  }
  return d;
}
}  // namespace

TEST(Weibull, KolmogorovSmirnovAgainstCdf) {
  // n = 20000: the 1% critical value of the KS statistic is 1.63/√n = 0.0115.
  const std::size_t n = 20000;
  for (const double m : {1.0, 2.0, 6.0, 50.0}) {
    const auto x = model::weibull_samples(42, 1, 0.05, m, n);
    EXPECT_LT(ks_weibull(x, 0.05, m), 1.63 / std::sqrt(static_cast<double>(n))) << "m = " << m;
    // The test can fail: the same sample against a wrong exponent is rejected.
    EXPECT_GT(ks_weibull(x, 0.05, m * 1.2), 1.63 / std::sqrt(static_cast<double>(n))) << "m = " << m;
  }
}

TEST(Weibull, SameSeedSameNumbers) {
  const auto a = model::weibull_samples(7, 3, 1.0, 2.0, 100);
  const auto b = model::weibull_samples(7, 3, 1.0, 2.0, 100);
  const auto c = model::weibull_samples(8, 3, 1.0, 2.0, 100);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}
