#include "model/build.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "model/random.hpp"

namespace crackle::model {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;

// Distinct streams of one seed, so that seeds and thresholds never share random numbers.
constexpr std::uint64_t kSeedStream = 0x5eed;
constexpr std::uint64_t kEpsStream = 0xe951;
constexpr std::uint64_t kThetaStream = 0x7e7a;

/// Sample uniformly on [lo, hi] ∩ [min, max]; the interval is never empty for valid scenes.
double sample_in(pcg64& rng, double lo, double hi, double min, double max) {
  const double a = std::max(lo, min), b = std::min(hi, max);
  return a + (b - a) * uniform01(rng);
}

/// Drop consecutive vertices closer than tol (clipping a vertex exactly on a line repeats it).
void dedupe(std::vector<Vec2>& p, double tol) {
  std::vector<Vec2> out;
  for (const Vec2& v : p)
    if (out.empty() || (v - out.back()).norm() > tol) out.push_back(v);
  while (out.size() > 1 && (out.front() - out.back()).norm() <= tol) out.pop_back();
  p.swap(out);
}

}  // namespace

std::vector<Vec2> make_seeds(const scene::SpecimenDef& def) {
  pcg64 rng(static_cast<std::uint64_t>(def.seed), kSeedStream);
  const double a = def.cell_size, L = def.length, H = def.height;
  const double margin = def.edge_margin * a;
  std::vector<Vec2> seeds;
  if (def.lattice == "poisson") {
    const auto n = static_cast<std::size_t>(std::llround(L * H / (a * a)));
    seeds.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double x = margin + (L - 2 * margin) * uniform01(rng);
      const double y = margin + (H - 2 * margin) * uniform01(rng);
      seeds.emplace_back(x, y);
    }
    return seeds;
  }
  // Vectorizable random lattice (Moukarzel & Herrmann 1992): one seed per a×a cell, uniform in
  // the centred sub-square of side disorder·a, kept `margin` away from the bar outline.
  const auto nx = static_cast<std::size_t>(std::ceil(L / a - 1e-9));
  const auto ny = static_cast<std::size_t>(std::ceil(H / a - 1e-9));
  const double half = 0.5 * def.disorder * a;
  seeds.reserve(nx * ny);
  for (std::size_t iy = 0; iy < ny; ++iy) {
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const double cx = std::min((static_cast<double>(ix) + 0.5) * a, 0.5 * (static_cast<double>(ix) * a + L));
      const double cy = std::min((static_cast<double>(iy) + 0.5) * a, 0.5 * (static_cast<double>(iy) * a + H));
      const double x = sample_in(rng, cx - half, cx + half, margin, L - margin);
      const double y = sample_in(rng, cy - half, cy + half, margin, H - margin);
      seeds.emplace_back(x, y);
    }
  }
  return seeds;
}

std::vector<double> weibull_samples(std::uint64_t seed, std::uint64_t stream, double lambda,
                                    double m, std::size_t n) {
  pcg64 rng(seed, stream);
  std::vector<double> x(n);
  for (auto& v : x) v = lambda * std::pow(-std::log(uniform_open0(rng)), 1.0 / m);
  return x;
}

Specimen build_specimen(const scene::SceneDef& scene) {
  const auto& sd = scene.specimen;
  Specimen sp;
  sp.length = sd.length;
  sp.height = sd.height;
  sp.cell_size = sd.cell_size;
  sp.thickness = sd.thickness;
  sp.density = sd.density;
  sp.weak_line_x = 0.5 * sd.length + sd.weak_line_offset;
  sp.tessellation_seed = static_cast<std::uint64_t>(sd.seed);
  sp.threshold_seed = static_cast<std::uint64_t>(scene.breaking.seed);

  const std::vector<Vec2> seeds = make_seeds(sd);
  const std::size_t n = seeds.size();
  std::vector<std::pair<K::Point_2, std::uint32_t>> pts;
  pts.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    pts.emplace_back(K::Point_2(seeds[k].x(), seeds[k].y()), static_cast<std::uint32_t>(k));
  Delaunay dt(pts.begin(), pts.end());
  if (dt.number_of_vertices() != n)
    throw std::runtime_error("specimen: duplicate Voronoi seeds (change specimen.seed)");

  // Neighbours from the Delaunay graph.
  std::vector<std::vector<std::uint32_t>> nbr(n);
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    const auto i = e->first->vertex(Delaunay::cw(e->second))->info();
    const auto j = e->first->vertex(Delaunay::ccw(e->second))->info();
    nbr[i].push_back(j);
    nbr[j].push_back(i);
  }

  // Cell i = Rect ∩ ⋂_j {x : (s_j - s_i)·x ≤ (s_j - s_i)·(s_i + s_j)/2}: the Voronoi cell clipped
  // to the bar, so the outline is straight (the plates need flat faces).
  const double tol = 1e-10 * sd.cell_size;
  std::vector<std::vector<Vec2>> cells(n);
  std::vector<Vec2> tmp;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<Vec2> c = {{0, 0}, {sd.length, 0}, {sd.length, sd.height}, {0, sd.height}};
    std::sort(nbr[i].begin(), nbr[i].end());
    for (const auto j : nbr[i]) {
      const Vec2 d = seeds[j] - seeds[i];
      geometry::clip_halfplane(c, d, d.dot(0.5 * (seeds[i] + seeds[j])), tmp);
      c.swap(tmp);
    }
    dedupe(c, tol);
    cells[i] = std::move(c);
  }

  sp.grains.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto mp = geometry::mass_properties(cells[i]);
    Grain& g = sp.grains[i];
    g.seed = seeds[i];
    g.centroid = mp.centroid;
    g.area = mp.area;
    g.mass = sd.density * sd.thickness * mp.area;
    g.inertia = sd.density * sd.thickness * mp.polar_moment;
    g.first_vertex = static_cast<std::uint32_t>(sp.vertices.size());
    g.n_vertices = static_cast<std::uint32_t>(cells[i].size());
    for (const Vec2& v : cells[i]) {
      sp.vertices.push_back(v - mp.centroid);
      if (v.x() < tol || v.y() < tol || v.x() > sd.length - tol || v.y() > sd.height - tol)
        g.on_boundary = true;
    }
  }

  // Beams: one per pair sharing an edge longer than min_edge. The shared edge is the part of
  // cell i's outline on the bisector of s_i s_j.
  for (std::uint32_t i = 0; i < n; ++i) {
    for (const auto j : nbr[i]) {
      if (j <= i) continue;
      const Vec2 d = seeds[j] - seeds[i];
      const Vec2 nrm = d / d.norm();
      const double c = nrm.dot(0.5 * (seeds[i] + seeds[j]));
      std::vector<Vec2> on;
      for (const Vec2& v : cells[i])
        if (std::abs(nrm.dot(v) - c) < 1e-9 * sd.cell_size) on.push_back(v);
      if (on.size() < 2) continue;
      if (on.size() > 2) {  // collinear vertices on the bisector: keep the two extremes
        const Vec2 t{-nrm.y(), nrm.x()};
        const auto [lo, hi] = std::minmax_element(
            on.begin(), on.end(), [&](const Vec2& a, const Vec2& b) { return t.dot(a) < t.dot(b); });
        on = {*lo, *hi};
      }
      const double w = (on[1] - on[0]).norm();
      if (w <= sd.min_edge) continue;
      Beam b;
      b.i = i;
      b.j = j;
      const Vec2 chord = sp.grains[j].centroid - sp.grains[i].centroid;
      b.l0 = chord.norm();
      b.width = w;
      b.area = w * sd.thickness;
      b.second_moment = sd.thickness * w * w * w / 12.0;
      b.angle0 = std::atan2(chord.y(), chord.x());
      b.edge_a = on[0];
      b.edge_b = on[1];
      const double xi = sp.grains[i].centroid.x() - sp.weak_line_x;
      const double xj = sp.grains[j].centroid.x() - sp.weak_line_x;
      if ((xi < 0.0 && xj > 0.0) || (xi > 0.0 && xj < 0.0)) {
        b.breakable = true;
        const double s = xi / (xi - xj);
        b.y_weak = sp.grains[i].centroid.y() + s * chord.y();
      }
      sp.beams.push_back(b);
    }
  }
  std::sort(sp.beams.begin(), sp.beams.end(),
            [](const Beam& a, const Beam& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });

  for (std::uint32_t k = 0; k < sp.beams.size(); ++k)
    if (sp.beams[k].breakable) sp.breakable.push_back(k);
  std::stable_sort(sp.breakable.begin(), sp.breakable.end(), [&](std::uint32_t a, std::uint32_t b) {
    return sp.beams[a].y_weak < sp.beams[b].y_weak;
  });

  // Thresholds, drawn in weak-line order from the bottom (model-brief §6): ε_th and Θ_th
  // independent, each from its own stream of the threshold seed.
  const auto& br = scene.breaking;
  const double unit = br.theta_unit == "degree" ? std::numbers::pi / 180.0 : 1.0;
  const auto eps = weibull_samples(sp.threshold_seed, kEpsStream, br.lambda_eps, br.m, sp.breakable.size());
  const auto th = weibull_samples(sp.threshold_seed, kThetaStream, br.lambda_theta * unit, br.m,
                                  sp.breakable.size());
  // Without disorder every beam breaks at the distribution's mean, λ Γ(1 + 1/m).
  const bool none = br.disorder == "none";
  const double mean = std::tgamma(1.0 + 1.0 / br.m);
  for (std::size_t k = 0; k < sp.breakable.size(); ++k) {
    sp.beams[sp.breakable[k]].eps_th = none ? br.lambda_eps * mean : eps[k];
    sp.beams[sp.breakable[k]].theta_th = none ? br.lambda_theta * unit * mean : th[k];
  }

  // Plates: supports under the bar ends, the loading plate on top, all touching with zero
  // overlap at t = 0 (model-brief §7.1).
  const auto& pd = scene.plates;
  const double h = 0.5 * pd.side;
  sp.plates = {Plate{{pd.support_inset, -h}, pd.side, false},
               Plate{{sd.length - pd.support_inset, -h}, pd.side, false},
               Plate{{0.5 * sd.length + pd.load_offset, sd.height + h}, pd.side, true}};
  return sp;
}

}  // namespace crackle::model
