// A hand-made specimen (four unit squares and a hexagon, five beams, three plates) and
// snapshots of it, plus helpers to read the written files back with VTK's own readers.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "geometry/polygon.hpp"
#include "model/snapshot.hpp"
#include "model/specimen.hpp"

namespace crackle::io::testing {

namespace fs = std::filesystem;
using geometry::Vec2;

/// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("crackle_io_" + std::string(info->test_suite_name()) +
                                         "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline void add_grain(model::Specimen& sp, Vec2 centroid, const std::vector<Vec2>& local,
                      bool boundary) {
  model::Grain g;
  g.centroid = centroid;
  g.seed = centroid + Vec2{0.01, -0.02};
  const geometry::MassProperties mp = geometry::mass_properties(local);
  g.area = mp.area;
  g.mass = sp.density * sp.thickness * mp.area;
  g.inertia = sp.density * sp.thickness * mp.polar_moment;
  g.first_vertex = static_cast<std::uint32_t>(sp.vertices.size());
  g.n_vertices = static_cast<std::uint32_t>(local.size());
  g.on_boundary = boundary;
  sp.vertices.insert(sp.vertices.end(), local.begin(), local.end());
  sp.grains.push_back(g);
}

inline void add_beam(model::Specimen& sp, std::uint32_t i, std::uint32_t j, Vec2 a, Vec2 b,
                     bool breakable, double eps_th, double theta_th) {
  model::Beam beam;
  beam.i = i;
  beam.j = j;
  const Vec2 d = sp.grains[j].centroid - sp.grains[i].centroid;
  beam.l0 = d.norm();
  beam.width = (b - a).norm();
  beam.area = beam.width * sp.thickness;
  beam.second_moment = sp.thickness * beam.width * beam.width * beam.width / 12.0;
  beam.angle0 = std::atan2(d.y(), d.x());
  beam.edge_a = a;
  beam.edge_b = b;
  beam.breakable = breakable;
  beam.eps_th = eps_th;
  beam.theta_th = theta_th;
  beam.y_weak = breakable ? 0.5 * (a.y() + b.y()) : 0.0;
  sp.beams.push_back(beam);
}

/// Grains 0..3: unit squares at (0.5, 0.5), (1.5, 0.5), (0.5, 1.5), (1.5, 1.5); grain 4: a
/// hexagon of circumradius 0.5 at (2.5, 0.5). Weak line x = 1. Beams sorted by (i, j):
/// 0 = (0,1) and 4 = (2,3) cross the weak line.
inline model::Specimen small_specimen() {
  model::Specimen sp;
  sp.length = 3.0;
  sp.height = 2.0;
  sp.cell_size = 1.0;
  sp.thickness = 1.0;
  sp.density = 1.3;
  sp.weak_line_x = 1.0;
  sp.tessellation_seed = 0xfedcba9876543210ULL;
  sp.threshold_seed = 42;
  const std::vector<Vec2> square{{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
  std::vector<Vec2> hexagon;
  for (int k = 0; k < 6; ++k) {
    const double a = std::numbers::pi / 3.0 * k;
    hexagon.emplace_back(0.5 * std::cos(a), 0.5 * std::sin(a));
  }
  add_grain(sp, {0.5, 0.5}, square, true);
  add_grain(sp, {1.5, 0.5}, square, true);
  add_grain(sp, {0.5, 1.5}, square, true);
  add_grain(sp, {1.5, 1.5}, square, false);
  add_grain(sp, {2.5, 0.5}, hexagon, true);
  add_beam(sp, 0, 1, {1.0, 0.0}, {1.0, 1.0}, true, 0.05 / 3.0, 0.1 / 7.0);
  add_beam(sp, 0, 2, {1.0, 1.0}, {0.0, 1.0}, false, 0.0, 0.0);
  add_beam(sp, 1, 3, {2.0, 1.0}, {1.0, 1.0}, false, 0.0, 0.0);
  add_beam(sp, 1, 4, {2.0, 0.5 - 0.25 * std::sqrt(3.0)}, {2.0, 0.5 + 0.25 * std::sqrt(3.0)}, false,
           0.0, 0.0);
  add_beam(sp, 2, 3, {1.0, 1.0}, {1.0, 2.0}, true, 0.06 / 3.0, 0.2 / 7.0);
  sp.breakable = {0, 4};
  sp.plates.push_back({.centre = {0.25, -0.25}, .side = 0.5, .moving = false});
  sp.plates.push_back({.centre = {2.75, -0.25}, .side = 0.5, .moving = false});
  sp.plates.push_back({.centre = {1.0, 2.25}, .side = 0.5, .moving = true});
  return sp;
}

/// A snapshot at step `step`: every grain displaced and rotated a little, with the beams in
/// `broken` (ids) broken at step 7 + their id.
inline model::Snapshot small_snapshot(const model::Specimen& sp, std::uint64_t step, double t,
                                      const std::vector<std::size_t>& broken = {}) {
  model::Snapshot s;
  s.specimen = &sp;
  s.step = step;
  s.t = t;
  s.deflection = 1e-3 * t;
  const std::size_t ng = sp.grains.size(), nb = sp.beams.size();
  for (std::size_t g = 0; g < ng; ++g) {
    const double k = static_cast<double>(g) + 1.0;
    s.position.push_back(sp.grains[g].centroid + Vec2{0.01 * k * t, -0.1 / 3.0 * t});
    s.angle.push_back((0.013 * k - 0.04) * t);
    s.velocity.emplace_back(0.1 / k, -0.2 / 3.0);
    s.omega.push_back(0.3 / k - 0.1);
    s.damage.push_back(0.0F);
  }
  for (std::size_t b = 0; b < nb; ++b) {
    const float x = static_cast<float>(b);
    s.eps.push_back((1e-3F * x - 1.7e-3F) * static_cast<float>(t));
    s.theta1.push_back(0.1F / (x + 3.0F));
    s.theta2.push_back(-0.1F / (x + 7.0F));
    s.failure.push_back(sp.beams[b].breakable ? 0.3F + 0.01F * x : 0.0F);
    s.broken.push_back(0);
    s.break_step.push_back(-1);
  }
  for (const std::size_t b : broken) {
    s.broken[b] = 1;
    s.break_step[b] = static_cast<std::int64_t>(7 + b);
    s.eps[b] = s.theta1[b] = s.theta2[b] = 0.0F;
    s.damage[sp.beams[b].i] += 0.25F;
    s.damage[sp.beams[b].j] += 0.25F;
  }
  for (const model::Plate& p : sp.plates)
    s.plate_centre.push_back(p.centre - (p.moving ? Vec2{0.0, s.deflection} : Vec2{0.0, 0.0}));
  s.tip_rank = broken.empty() ? 0 : 1;
  s.tip_y = broken.empty() ? 0.5 : 1.5;
  s.fpz_top_y = s.tip_y + 0.25;
  return s;
}

/// n unit squares in a row, joined by n - 1 beams (for tests that need many beams).
inline model::Specimen chain_specimen(std::size_t n) {
  model::Specimen sp;
  sp.length = static_cast<double>(n);
  sp.height = 1.0;
  sp.weak_line_x = 0.5 * static_cast<double>(n);
  const std::vector<Vec2> square{{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
  for (std::size_t g = 0; g < n; ++g)
    add_grain(sp, {static_cast<double>(g) + 0.5, 0.5}, square, true);
  for (std::size_t g = 0; g + 1 < n; ++g) {
    const double x = static_cast<double>(g) + 1.0;
    add_beam(sp, static_cast<std::uint32_t>(g), static_cast<std::uint32_t>(g + 1), {x, 0.0},
             {x, 1.0}, false, 0.0, 0.0);
  }
  return sp;
}

/// The chain at rest.
inline model::Snapshot chain_snapshot(const model::Specimen& sp) {
  model::Snapshot s;
  s.specimen = &sp;
  for (const model::Grain& g : sp.grains) s.position.push_back(g.centroid);
  s.angle.assign(sp.grains.size(), 0.0);
  s.velocity.assign(sp.grains.size(), Vec2{0.0, 0.0});
  s.omega.assign(sp.grains.size(), 0.0);
  s.damage.assign(sp.grains.size(), 0.0F);
  s.eps.assign(sp.beams.size(), 0.0F);
  s.theta1 = s.theta2 = s.failure = s.eps;
  s.broken.assign(sp.beams.size(), 0);
  s.break_step.assign(sp.beams.size(), -1);
  return s;
}

/// Reads a .vtu back with VTK's XML reader; fails the test if VTK reports an error.
inline vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& path) {
  EXPECT_TRUE(fs::is_regular_file(path)) << path;
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0UL) << path;
  return vtkSmartPointer<vtkUnstructuredGrid>(reader->GetOutput());
}

inline vtkDataArray* cell_array(vtkUnstructuredGrid* grid, const char* name) {
  vtkDataArray* a = grid->GetCellData()->GetArray(name);
  EXPECT_NE(a, nullptr) << "no cell array " << name;
  return a;
}

inline vtkDataArray* field_array(vtkUnstructuredGrid* grid, const char* name) {
  vtkDataArray* a = vtkDataArray::SafeDownCast(grid->GetFieldData()->GetAbstractArray(name));
  EXPECT_NE(a, nullptr) << "no field array " << name;
  return a;
}

/// Concatenation without `"literal" + std::string` (GCC 12 flags it with a false -Wrestrict).
template <class... Parts>
std::string concat(const Parts&... parts) {
  std::string out;
  (out.append(std::string_view(parts)), ...);
  return out;
}

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// Files anywhere under `dir` whose name ends in ".tmp".
inline std::vector<fs::path> tmp_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") out.push_back(e.path());
  return out;
}

}  // namespace crackle::io::testing
