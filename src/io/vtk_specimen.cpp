#include "io/vtk_specimen.hpp"

#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt64Array.h>
#include <vtkUnsignedCharArray.h>

#include "io/vtk_grid.hpp"

namespace crackle::io {

namespace {

using geometry::Vec2;

void write_grains(const model::Specimen& sp, const std::filesystem::path& path,
                  const VtuOptions& options) {
  const std::size_t n = sp.grains.size();
  std::vector<Vec2> centroid(n);
  for (std::size_t g = 0; g < n; ++g) centroid[g] = sp.grains[g].centroid;
  const std::vector<double> zero(n, 0.0);  // initial orientation φ = 0
  auto grid = detail::grain_grid(sp, centroid, zero);

  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", n);
  auto* area = detail::add_array<vtkDoubleArray>(cd, "area", n);
  auto* mass = detail::add_array<vtkDoubleArray>(cd, "mass", n);
  auto* inertia = detail::add_array<vtkDoubleArray>(cd, "inertia", n);
  auto* boundary = detail::add_array<vtkUnsignedCharArray>(cd, "boundary", n);
  for (std::size_t g = 0; g < n; ++g) {
    const vtkIdType c = detail::vtk_id(g);
    const model::Grain& grain = sp.grains[g];
    id->SetValue(c, c);
    area->SetValue(c, grain.area);
    mass->SetValue(c, grain.mass);
    inertia->SetValue(c, grain.inertia);
    boundary->SetValue(c, grain.on_boundary ? 1 : 0);
  }

  // The specimen's scalars travel with the geometry, so one file identifies its run.
  vtkFieldData* fd = grid->GetFieldData();
  const std::pair<const char*, double> scalars[] = {
      {"length", sp.length},       {"height", sp.height},   {"cell_size", sp.cell_size},
      {"thickness", sp.thickness}, {"density", sp.density}, {"weak_line_x", sp.weak_line_x}};
  for (const auto& [name, value] : scalars)
    detail::add_array<vtkDoubleArray>(fd, name, 1)->SetValue(0, value);
  detail::add_array<vtkTypeUInt64Array>(fd, "tessellation_seed", 1)
      ->SetValue(0, sp.tessellation_seed);
  detail::add_array<vtkTypeUInt64Array>(fd, "threshold_seed", 1)->SetValue(0, sp.threshold_seed);

  detail::write_vtu_atomic(grid, path, options);
}

void write_beams(const model::Specimen& sp, const std::filesystem::path& path,
                 const VtuOptions& options) {
  const std::size_t n = sp.beams.size();
  std::vector<Vec2> centroid(sp.grains.size());
  for (std::size_t g = 0; g < centroid.size(); ++g) centroid[g] = sp.grains[g].centroid;
  auto grid = detail::beam_grid(sp, centroid);

  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", n);
  auto* gi = detail::add_array<vtkTypeInt64Array>(cd, "grain_i", n);
  auto* gj = detail::add_array<vtkTypeInt64Array>(cd, "grain_j", n);
  auto* l0 = detail::add_array<vtkDoubleArray>(cd, "l0", n);
  auto* width = detail::add_array<vtkDoubleArray>(cd, "width", n);
  auto* breakable = detail::add_array<vtkUnsignedCharArray>(cd, "breakable", n);
  auto* eps_th = detail::add_array<vtkDoubleArray>(cd, "eps_th", n);
  auto* theta_th = detail::add_array<vtkDoubleArray>(cd, "theta_th", n);
  auto* y_weak = detail::add_array<vtkDoubleArray>(cd, "y_weak", n);
  for (std::size_t b = 0; b < n; ++b) {
    const vtkIdType c = detail::vtk_id(b);
    const model::Beam& beam = sp.beams[b];
    id->SetValue(c, c);
    gi->SetValue(c, beam.i);
    gj->SetValue(c, beam.j);
    l0->SetValue(c, beam.l0);
    width->SetValue(c, beam.width);
    breakable->SetValue(c, beam.breakable ? 1 : 0);
    eps_th->SetValue(c, beam.eps_th);
    theta_th->SetValue(c, beam.theta_th);
    y_weak->SetValue(c, beam.y_weak);
  }
  detail::write_vtu_atomic(grid, path, options);
}

void write_plates(const model::Specimen& sp, const std::filesystem::path& path,
                  const VtuOptions& options) {
  const std::size_t n = sp.plates.size();
  std::vector<Vec2> centre(n);
  for (std::size_t p = 0; p < n; ++p) centre[p] = sp.plates[p].centre;
  auto grid = detail::plate_grid(sp, centre);
  vtkCellData* cd = grid->GetCellData();
  auto* id = detail::add_array<vtkTypeInt64Array>(cd, "id", n);
  auto* moving = detail::add_array<vtkUnsignedCharArray>(cd, "moving", n);
  for (std::size_t p = 0; p < n; ++p) {
    id->SetValue(detail::vtk_id(p), detail::vtk_id(p));
    moving->SetValue(detail::vtk_id(p), sp.plates[p].moving ? 1 : 0);
  }
  detail::write_vtu_atomic(grid, path, options);
}

}  // namespace

VtuReport write_specimen_vtu(const model::Specimen& specimen, const std::filesystem::path& dir,
                             const VtuOptions& options) {
  std::filesystem::create_directories(dir);
  VtuReport report;
  const auto emit = [&](const char* set, std::size_t cells, auto writer) {
    if (cells == 0) {
      report.skipped.emplace_back(set);
      return;
    }
    const std::filesystem::path path = dir / (std::string(set) + ".vtu");
    writer(specimen, path, options);
    report.written.push_back(path);
  };
  emit("grains", specimen.grains.size(), write_grains);
  emit("beams", specimen.beams.size(), write_beams);
  emit("plates", specimen.plates.size(), write_plates);
  return report;
}

}  // namespace crackle::io
