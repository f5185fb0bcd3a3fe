// Shared by the world tests: a row of n squares joined by beams (an exactly solvable specimen),
// a hash of exact bit patterns, and for the bonded-overlap tests a cell moved rigidly and the
// shared-edge certificate of a beam's two cells.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "geometry/convex.hpp"
#include "model/specimen.hpp"

namespace crackle::testing_support {

using geometry::Vec2;

/// n unit squares side by side along x, centroids at (k + ½, ½), each pair of neighbours
/// joined by one beam across their shared edge (l0 = 1, w = 1, A_b = 1, I_b = 1/12).
inline model::Specimen square_row(int n, double side = 1.0) {
  model::Specimen sp;
  sp.length = n * side;
  sp.height = side;
  sp.cell_size = side;
  sp.weak_line_x = 0.5 * n * side;
  const double h = 0.5 * side;
  const std::vector<Vec2> local = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (int g = 0; g < n; ++g) {
    model::Grain gr;
    gr.centroid = {(g + 0.5) * side, h};
    gr.seed = gr.centroid;
    gr.area = side * side;
    gr.mass = side * side;
    gr.inertia = gr.mass * side * side / 6.0;
    gr.first_vertex = static_cast<std::uint32_t>(sp.vertices.size());
    gr.n_vertices = 4;
    gr.on_boundary = true;
    sp.vertices.insert(sp.vertices.end(), local.begin(), local.end());
    sp.grains.push_back(gr);
  }
  for (int g = 0; g + 1 < n; ++g) {
    model::Beam b;
    b.i = static_cast<std::uint32_t>(g);
    b.j = static_cast<std::uint32_t>(g + 1);
    b.l0 = side;
    b.width = side;
    b.area = side;
    b.second_moment = side * side * side / 12.0;
    b.edge_a = {(g + 1) * side, 0.0};
    b.edge_b = {(g + 1) * side, side};
    sp.beams.push_back(b);
  }
  return sp;
}

/// FNV-1a over raw bytes: a hash of exact bit patterns.
struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  template <class T>
  void add(const T& v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ULL;
  }
};

/// Cell g moved rigidly: rotated by phi about its rest centroid and shifted by d.
inline std::vector<Vec2> moved(const model::Specimen& sp, std::size_t g, const Vec2& d, double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  std::vector<Vec2> p;
  for (const Vec2& l : sp.local_vertices(g))
    p.push_back(sp.grains[g].centroid + d + Vec2(c * l.x() - s * l.y(), s * l.x() + c * l.y()));
  return p;
}

/// Index of the vertex of P at x (rest positions), or -1.
inline std::int32_t vertex_at(const std::vector<Vec2>& P, const Vec2& x) {
  for (std::size_t k = 0; k < P.size(); ++k)
    if ((P[k] - x).norm() < 1e-9) return static_cast<std::int32_t>(k);
  return -1;
}

/// The certificate of beam b's two cells from their rest shapes (i0 < 0: none).
inline geometry::SharedEdgeCert certificate(const model::Specimen& sp, const model::Beam& b) {
  const auto Pi0 = sp.initial_polygon(b.i), Pj0 = sp.initial_polygon(b.j);
  const std::int32_t ia = vertex_at(Pi0, b.edge_a), ib = vertex_at(Pi0, b.edge_b);
  const std::int32_t ja = vertex_at(Pj0, b.edge_a), jb = vertex_at(Pj0, b.edge_b);
  if (ia < 0 || ib < 0 || ja < 0 || jb < 0) return {};
  const auto ni = static_cast<std::int32_t>(Pi0.size()), nj = static_cast<std::int32_t>(Pj0.size());
  const std::int32_t i0 = (ia + 1) % ni == ib ? ia : ib, j0 = (ja + 1) % nj == jb ? ja : jb;
  return geometry::shared_edge_certificate(Pi0, Pj0, i0, j0);
}

}  // namespace crackle::testing_support
