// Shared by the world tests: a row of n squares joined by beams (an exactly solvable specimen),
// and a hash of exact bit patterns.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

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

}  // namespace crackle::testing_support
