// A hand-made specimen for renderer tests: nx × ny unit squares (l_p = 1), beams between
// edge neighbours, the weak line at x = nx/2, three unit plates. No tessellation needed.
#pragma once

#include <cstdlib>
#include <vector>

#include "model/snapshot.hpp"
#include "model/specimen.hpp"

namespace crackle::render::test {

inline const bool kNoDisplay = [] {
  unsetenv("DISPLAY");  // the renderer must work without an X server
  unsetenv("WAYLAND_DISPLAY");
  return true;
}();

inline model::Specimen grid_specimen(int nx, int ny, double plate_side = 1.0) {
  using model::Vec2;
  model::Specimen s;
  s.length = nx;
  s.height = ny;
  s.weak_line_x = nx / 2;
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c) {
      model::Grain g;
      g.centroid = Vec2(c + 0.5, r + 0.5);
      g.seed = g.centroid;
      g.area = 1.0;
      g.mass = 1.0;
      g.first_vertex = static_cast<std::uint32_t>(s.vertices.size());
      g.n_vertices = 4;
      for (const Vec2& v : {Vec2(-0.5, -0.5), Vec2(0.5, -0.5), Vec2(0.5, 0.5), Vec2(-0.5, 0.5)})
        s.vertices.push_back(v);
      s.grains.push_back(g);
    }
  auto id = [nx](int c, int r) { return static_cast<std::uint32_t>(r * nx + c); };
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c) {
      if (c + 1 < nx) {
        model::Beam b;
        b.i = id(c, r);
        b.j = id(c + 1, r);
        b.l0 = 1.0;
        b.width = 1.0;
        b.edge_a = Vec2(c + 1, r);
        b.edge_b = Vec2(c + 1, r + 1);
        b.breakable = (c + 1 == nx / 2);
        b.y_weak = r + 0.5;
        b.angle0 = 0.0;
        s.beams.push_back(b);
      }
      if (r + 1 < ny) {
        model::Beam b;
        b.i = id(c, r);
        b.j = id(c, r + 1);
        b.l0 = 1.0;
        b.width = 1.0;
        b.edge_a = Vec2(c, r + 1);
        b.edge_b = Vec2(c + 1, r + 1);
        b.angle0 = 1.5707963267948966;
        s.beams.push_back(b);
      }
    }
  for (std::uint32_t b = 0; b < s.beams.size(); ++b)
    if (s.beams[b].breakable) s.breakable.push_back(b);  // rows ascend, so sorted by y_weak
  const double h = plate_side / 2;
  s.plates.push_back({Vec2(1.0, -h), plate_side, false});
  s.plates.push_back({Vec2(nx - 1.0, -h), plate_side, false});
  s.plates.push_back({Vec2(nx / 2, ny + h), plate_side, true});
  return s;
}

/// Index of the beam joining grains i and j (throws if none).
inline std::size_t beam_between(const model::Specimen& s, std::uint32_t i, std::uint32_t j) {
  for (std::size_t b = 0; b < s.beams.size(); ++b)
    if (s.beams[b].i == i && s.beams[b].j == j) return b;
  std::abort();
}

/// The undeformed state: every grain at its centroid, nothing broken, no strain.
inline model::Snapshot rest_snapshot(const model::Specimen& s) {
  model::Snapshot snap;
  snap.specimen = &s;
  for (const auto& g : s.grains) {
    snap.position.push_back(g.centroid);
    snap.angle.push_back(0.0);
    snap.velocity.emplace_back(0.0, 0.0);
    snap.omega.push_back(0.0);
    snap.damage.push_back(0.0F);
  }
  const std::size_t nb = s.beams.size();
  snap.eps.assign(nb, 0.0F);
  snap.theta1.assign(nb, 0.0F);
  snap.theta2.assign(nb, 0.0F);
  snap.failure.assign(nb, 0.0F);
  snap.broken.assign(nb, 0);
  snap.break_step.assign(nb, -1);
  for (const auto& p : s.plates) snap.plate_centre.push_back(p.centre);
  snap.tip_rank = 0;
  snap.tip_y = s.breakable.empty() ? 0.0 : s.beams[s.breakable[0]].y_weak;
  snap.fpz_top_y = snap.tip_y;
  return snap;
}

/// Break the weak-line beams of the given ranks and update tip_rank / tip_y / fpz_top_y.
inline void break_ranks(const model::Specimen& s, model::Snapshot& snap, const std::vector<int>& ranks) {
  for (int r : ranks) {
    const auto b = s.breakable[static_cast<std::size_t>(r)];
    snap.broken[b] = 1;
    snap.eps[b] = 0.0F;
    snap.break_step[b] = 1;
  }
  snap.tip_rank = -1;
  for (std::size_t r = 0; r < s.breakable.size(); ++r)
    if (snap.broken[s.breakable[r]] == 0) {
      snap.tip_rank = static_cast<int>(r);
      break;
    }
  snap.tip_y = snap.tip_rank >= 0 ? s.beams[s.breakable[static_cast<std::size_t>(snap.tip_rank)]].y_weak
                                  : s.height;
  snap.fpz_top_y = snap.tip_y;
  for (std::size_t r = 0; r < s.breakable.size(); ++r)
    if (snap.broken[s.breakable[r]] != 0 && s.beams[s.breakable[r]].y_weak > snap.fpz_top_y)
      snap.fpz_top_y = s.beams[s.breakable[r]].y_weak;
}

}  // namespace crackle::render::test
