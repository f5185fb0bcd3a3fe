#include "io/vtk_series.hpp"

#include <fmt/format.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "io/vtk_grid.hpp"
#include "io/output_dir.hpp"

namespace crackle::io {

namespace {

using geometry::Vec2;

enum SetIndex : std::size_t { grains = 0, beams, cracks, plates, tip };
static_assert(series_sets[grains] == "grains" && series_sets[beams] == "beams" &&
              series_sets[cracks] == "cracks" && series_sets[plates] == "plates" &&
              series_sets[tip] == "tip");

template <class V>
void check_size(const V& v, std::size_t n, const char* what) {
  if (v.size() != n)
    throw std::invalid_argument(fmt::format(
        "VtuSeries: snapshot has {} entries in {}, the specimen needs {}", v.size(), what, n));
}

void check(const model::Snapshot& s, const model::Specimen& sp) {
  const std::size_t g = sp.grains.size(), b = sp.beams.size();
  check_size(s.position, g, "position");
  check_size(s.angle, g, "angle");
  check_size(s.velocity, g, "velocity");
  check_size(s.omega, g, "omega");
  check_size(s.damage, g, "damage");
  check_size(s.eps, b, "eps");
  check_size(s.theta1, b, "theta1");
  check_size(s.theta2, b, "theta2");
  check_size(s.failure, b, "failure");
  check_size(s.broken, b, "broken");
  check_size(s.break_step, b, "break_step");
  check_size(s.plate_centre, sp.plates.size(), "plate_centre");
}

vtkSmartPointer<vtkUnstructuredGrid> grains_frame(const model::Specimen& sp,
                                                  const model::Snapshot& s) {
  const std::size_t n = sp.grains.size();
  auto grid = detail::grain_grid(sp, s.position, s.angle);
  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", n);
  auto* velocity = detail::add_array<vtkFloatArray>(cd, "velocity", n, 3);
  auto* angle = detail::add_array<vtkFloatArray>(cd, "angle", n);
  auto* omega = detail::add_array<vtkFloatArray>(cd, "omega", n);
  auto* damage = detail::add_array<vtkFloatArray>(cd, "damage", n);
  for (std::size_t g = 0; g < n; ++g) {
    const vtkIdType c = detail::vtk_id(g);
    id->SetValue(c, c);
    velocity->SetTypedComponent(c, 0, static_cast<float>(s.velocity[g].x()));
    velocity->SetTypedComponent(c, 1, static_cast<float>(s.velocity[g].y()));
    velocity->SetTypedComponent(c, 2, 0.0F);
    angle->SetValue(c, static_cast<float>(s.angle[g]));
    omega->SetValue(c, static_cast<float>(s.omega[g]));
    damage->SetValue(c, s.damage[g]);
  }
  return grid;
}

/// The rendered frames' automatic colour range (render::strain_range with its defaults): the
/// 98th percentile of |eps| over the intact beams, at least 1e-9. A percentile rather than
/// the maximum, so that a few beams crushed under a plate do not wash out the rest.
double auto_eps_range(const model::Snapshot& s) {
  std::vector<float> mag;
  mag.reserve(s.eps.size());
  for (std::size_t b = 0; b < s.eps.size(); ++b)
    if (s.broken[b] == 0) mag.push_back(std::fabs(s.eps[b]));
  if (mag.empty()) return 1e-9;
  const double n = static_cast<double>(mag.size());
  const auto k = static_cast<std::size_t>(std::clamp(std::ceil(0.98 * n) - 1.0, 0.0, n - 1.0));
  std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(k), mag.end());
  return std::max(static_cast<double>(mag[k]), 1e-9);
}

vtkSmartPointer<vtkUnstructuredGrid> beams_frame(const model::Specimen& sp,
                                                 const model::Snapshot& s) {
  const std::size_t n = sp.beams.size();
  auto grid = detail::beam_grid(sp, s.position);
  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", n);
  auto* eps = detail::add_array<vtkFloatArray>(cd, "eps", n);
  auto* theta1 = detail::add_array<vtkFloatArray>(cd, "theta1", n);
  auto* theta2 = detail::add_array<vtkFloatArray>(cd, "theta2", n);
  auto* failure = detail::add_array<vtkFloatArray>(cd, "failure", n);
  auto* broken = detail::add_array<vtkUnsignedCharArray>(cd, "broken", n);
  auto* breakable = detail::add_array<vtkUnsignedCharArray>(cd, "breakable", n);
  auto* break_step = detail::add_array<vtkTypeInt64Array>(cd, "break_step", n);
  for (std::size_t b = 0; b < n; ++b) {
    const vtkIdType c = detail::vtk_id(b);
    id->SetValue(c, c);
    eps->SetValue(c, s.eps[b]);
    theta1->SetValue(c, s.theta1[b]);
    theta2->SetValue(c, s.theta2[b]);
    failure->SetValue(c, s.failure[b]);
    broken->SetValue(c, s.broken[b] != 0 ? 1 : 0);
    breakable->SetValue(c, sp.beams[b].breakable ? 1 : 0);
    break_step->SetValue(c, s.break_step[b]);
  }
  detail::add_array<vtkDoubleArray>(grid->GetFieldData(), "eps_range", 1)
      ->SetValue(0, auto_eps_range(s));
  return grid;
}

/// The crack path of a broken beam is its shared edge, which at creation belongs to both
/// grains; once they separate we draw it where grain i carries it (edge_a/edge_b are world
/// points at t = 0, so local = edge - centroid_i).
std::vector<std::size_t> broken_beams(const model::Snapshot& s) {
  std::vector<std::size_t> out;
  for (std::size_t b = 0; b < s.broken.size(); ++b)
    if (s.broken[b] != 0) out.push_back(b);
  return out;
}

vtkSmartPointer<vtkUnstructuredGrid> cracks_frame(const model::Specimen& sp,
                                                  const model::Snapshot& s,
                                                  const std::vector<std::size_t>& which) {
  std::vector<Vec2> ends;
  ends.reserve(2 * which.size());
  for (const std::size_t b : which) {
    const model::Beam& beam = sp.beams[b];
    const std::size_t g = beam.i;
    const Vec2& c0 = sp.grains[g].centroid;
    const double c = std::cos(s.angle[g]), sn = std::sin(s.angle[g]);
    ends.push_back(detail::place(s.position[g], c, sn, beam.edge_a - c0));
    ends.push_back(detail::place(s.position[g], c, sn, beam.edge_b - c0));
  }
  auto grid = detail::segment_grid(ends);
  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", which.size());
  auto* break_step = detail::add_array<vtkTypeInt64Array>(cd, "break_step", which.size());
  auto* y_weak = detail::add_array<vtkDoubleArray>(cd, "y_weak", which.size());
  for (std::size_t k = 0; k < which.size(); ++k) {
    const vtkIdType c = detail::vtk_id(k);
    id->SetValue(c, detail::vtk_id(which[k]));
    break_step->SetValue(c, s.break_step[which[k]]);
    y_weak->SetValue(c, sp.beams[which[k]].y_weak);
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> plates_frame(const model::Specimen& sp,
                                                  const model::Snapshot& s) {
  const std::size_t n = sp.plates.size();
  auto grid = detail::plate_grid(sp, s.plate_centre);
  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", n);
  auto* moving = detail::add_array<vtkUnsignedCharArray>(cd, "moving", n);
  for (std::size_t p = 0; p < n; ++p) {
    id->SetValue(detail::vtk_id(p), detail::vtk_id(p));
    moving->SetValue(detail::vtk_id(p), sp.plates[p].moving ? 1 : 0);
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> tip_frame(const model::Specimen& sp,
                                               const model::Snapshot& s) {
  const Vec2 marker{sp.weak_line_x, s.tip_y};
  auto grid = detail::vertex_grid(std::span<const Vec2>(&marker, 1));
  vtkCellData* cd = grid->GetCellData();
  detail::add_array<vtkDoubleArray>(cd, "tip_y", 1)->SetValue(0, s.tip_y);
  detail::add_array<vtkDoubleArray>(cd, "fpz_top_y", 1)->SetValue(0, s.fpz_top_y);
  detail::add_array<vtkTypeInt32Array>(cd, "tip_rank", 1)->SetValue(0, s.tip_rank);
  return grid;
}

}  // namespace

VtuSeries::VtuSeries(std::filesystem::path dir, const model::Specimen& specimen, VtuOptions options)
    : dir_(std::move(dir)), specimen_(&specimen), options_(options) {
  std::filesystem::create_directories(dir_ / "vtu");
  // An index left by an earlier run here would name its frames until this run rewrites it
  // (cracks.pvd only at the first break): remove them all now.
  for (const std::string_view set : series_sets) {
    const std::string stem(set);
    std::filesystem::remove(dir_ / (stem + ".pvd"));
    std::filesystem::remove(dir_ / (stem + ".vtu.series"));
  }
}

VtuReport VtuSeries::write(const model::Snapshot& snapshot) {
  const model::Specimen& sp = *specimen_;
  check(snapshot, sp);
  const std::vector<std::size_t> broken = broken_beams(snapshot);

  // A set with no cells this frame is skipped: no file, no index entry.
  std::array<vtkSmartPointer<vtkUnstructuredGrid>, series_sets.size()> grids;
  if (!sp.grains.empty()) grids[grains] = grains_frame(sp, snapshot);
  if (!sp.beams.empty()) grids[beams] = beams_frame(sp, snapshot);
  if (!broken.empty()) grids[cracks] = cracks_frame(sp, snapshot, broken);
  if (!sp.plates.empty()) grids[plates] = plates_frame(sp, snapshot);
  grids[tip] = tip_frame(sp, snapshot);

  VtuReport report;
  for (std::size_t set = 0; set < grids.size(); ++set) {
    if (!grids[set]) {
      report.skipped.emplace_back(series_sets[set]);
      continue;
    }
    detail::add_time(grids[set], snapshot.t, snapshot.step, snapshot.deflection);
    const std::string name = fmt::format("{}_{:06}.vtu", series_sets[set], frames_);
    const std::filesystem::path path = dir_ / "vtu" / name;
    detail::write_vtu_atomic(grids[set], path, options_);
    report.written.push_back(path);
    index_[set].push_back({snapshot.t, "vtu/" + name});
  }
  ++frames_;
  // Indices last: they only ever name files that are complete.
  for (std::size_t set = 0; set < grids.size(); ++set)
    if (grids[set]) rewrite_index(set);
  return report;
}

void VtuSeries::state(model::StateArchive& ar) {
  ar.tag("vtu_series");
  std::uint64_t frames = frames_;
  ar.pod(frames);
  frames_ = static_cast<std::size_t>(frames);
  for (auto& entries : index_) {
    std::vector<double> times;
    std::vector<std::string> files;
    for (const auto& e : entries) {
      times.push_back(e.time);
      files.push_back(e.file);
    }
    ar.vec(times);
    std::uint64_t n = files.size();
    ar.pod(n);
    if (ar.loading()) {
      if (n != times.size()) throw model::StateArchiveError("checkpoint state: a VTU index of unequal arrays");
      files.resize(times.size());
    }
    for (auto& f : files) ar.str(f);
    if (ar.loading()) {
      entries.clear();
      for (std::size_t k = 0; k < times.size(); ++k) entries.push_back({times[k], files[k]});
    }
  }
  if (ar.loading())
    for (std::size_t set = 0; set < index_.size(); ++set) {
      if (!index_[set].empty()) {
        rewrite_index(set);
      } else {
        const std::string stem(series_sets[set]);
        std::filesystem::remove(dir_ / (stem + ".pvd"));
        std::filesystem::remove(dir_ / (stem + ".vtu.series"));
      }
    }
}

void VtuSeries::rewrite_index(std::size_t set) const {
  const std::string stem(series_sets[set]);
  io::write_text_atomic(dir_ / (stem + ".pvd"), detail::pvd_text(index_[set]));
  io::write_text_atomic(dir_ / (stem + ".vtu.series"), detail::series_text(index_[set]));
}

}  // namespace crackle::io
