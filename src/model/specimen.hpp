// The specimen: polygons (grains), beams, the weak line and the loading plates, as built
// from a scene before any dynamics. Creation geometry only (cold data); the physics World
// copies what its hot loops need into its own arrays.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "geometry/polygon.hpp"

namespace crackle::model {

using geometry::Vec2;

/// One rigid convex polygon. Vertices are stored in Specimen::vertices, relative to the
/// centroid at the initial orientation φ = 0, counter-clockwise.
struct Grain {
  Vec2 centroid{0.0, 0.0};   ///< initial centre of mass [l_p]
  Vec2 seed{0.0, 0.0};       ///< Voronoi seed of the cell [l_p]
  double area = 0.0;         ///< [l_p²]
  double mass = 0.0;         ///< ρ t A [ρ l_p³]
  double inertia = 0.0;      ///< moment of inertia about the centroid, ρ t ∫r² dA
  std::uint32_t first_vertex = 0;  ///< index into Specimen::vertices
  std::uint32_t n_vertices = 0;
  bool on_boundary = false;  ///< has an edge on the bar's outline
};

/// One Euler–Bernoulli beam joining the centres of mass of grains i < j (model-brief §5.1).
struct Beam {
  std::uint32_t i = 0, j = 0;
  double l0 = 0.0;           ///< rest length = initial centroid distance [l_p]
  double width = 0.0;        ///< w = length of the shared Voronoi edge [l_p]
  double area = 0.0;         ///< A_b = w t
  double second_moment = 0.0;///< I_b = t w³ / 12
  double angle0 = 0.0;       ///< initial chord angle atan2(d_y, d_x) [rad]
  Vec2 edge_a{0.0, 0.0}, edge_b{0.0, 0.0};  ///< shared edge end points (the crack path)
  bool breakable = false;    ///< chord crosses the weak line
  double eps_th = 0.0;       ///< Weibull strain threshold (breakable beams only)
  double theta_th = 0.0;     ///< Weibull angle threshold [rad] (breakable beams only)
  double y_weak = 0.0;       ///< height where the initial chord crosses the weak line [l_p]
};

/// A kinematic square loading plate (model-brief §4.6).
struct Plate {
  Vec2 centre{0.0, 0.0};
  double side = 0.0;
  bool moving = false;       ///< the top plate moves down at v0; the supports are fixed
  /// CCW corners of the square at the initial position.
  [[nodiscard]] std::vector<Vec2> corners() const;
};

struct Specimen {
  double length = 0.0;       ///< L [l_p]
  double height = 0.0;       ///< L_c [l_p]
  double cell_size = 1.0;    ///< a = l_p
  double thickness = 1.0;    ///< t
  double density = 1.0;      ///< ρ
  double weak_line_x = 0.0;  ///< x of the weak line [l_p]

  std::vector<Grain> grains;
  std::vector<Vec2> vertices;   ///< all grains' vertices, relative to their centroid
  std::vector<Beam> beams;      ///< sorted by (i, j), each with i < j
  std::vector<std::uint32_t> breakable;  ///< beam ids of the weak line, sorted by y_weak
  std::vector<Plate> plates;    ///< [0] left support, [1] right support, [2] loading (top)

  std::uint64_t tessellation_seed = 0;
  std::uint64_t threshold_seed = 0;

  [[nodiscard]] std::span<const Vec2> local_vertices(std::size_t g) const {
    return {vertices.data() + grains[g].first_vertex, grains[g].n_vertices};
  }
  /// World-frame vertices of grain g at the initial position.
  [[nodiscard]] std::vector<Vec2> initial_polygon(std::size_t g) const;
  [[nodiscard]] double mean_grain_area() const;
};

}  // namespace crackle::model
