// Internal to crackle_io (not included outside src/io): the VTK pieces the specimen and
// time-series writers share: grids of grains, beams and plates at given placements, typed
// cell/field arrays, atomic XML writing, and the two time-series index formats.
#pragma once

#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/vtk_output.hpp"
#include "model/specimen.hpp"

namespace crackle::io::detail {

using geometry::Vec2;

inline vtkIdType vtk_id(std::size_t i) { return static_cast<vtkIdType>(i); }

/// A point of a rigid body: r + R(φ) local, with (c, s) = (cos φ, sin φ). The same
/// expression as model::Snapshot::polygon, so the files agree with the renderer bit for bit.
inline Vec2 place(const Vec2& r, double c, double s, const Vec2& local) {
  return {r.x() + c * local.x() - s * local.y(), r.y() + s * local.x() + c * local.y()};
}

/// Grains as VTK_POLYGON cells, grain g placed at (position[g], angle[g]). Each polygon owns
/// its points (grains move apart once the beams break), so point ids run consecutively.
vtkSmartPointer<vtkUnstructuredGrid> grain_grid(const model::Specimen& specimen,
                                                std::span<const Vec2> position,
                                                std::span<const double> angle);

/// Beams as VTK_LINE cells; the points are the grain centres (point i = grain i).
vtkSmartPointer<vtkUnstructuredGrid> beam_grid(const model::Specimen& specimen,
                                               std::span<const Vec2> centre);

/// Plates as VTK_POLYGON squares centred at centre[p] (Plate::corners of a moved copy).
vtkSmartPointer<vtkUnstructuredGrid> plate_grid(const model::Specimen& specimen,
                                                std::span<const Vec2> centre);

/// Line cells between consecutive point pairs (2k, 2k+1), or vertex cells, one per point.
vtkSmartPointer<vtkUnstructuredGrid> segment_grid(std::span<const Vec2> end_points);
vtkSmartPointer<vtkUnstructuredGrid> vertex_grid(std::span<const Vec2> points);

/// Adds a named array of `tuples` × `components` to `data` (cell, point or field data)
/// and returns it for filling; `data` holds the only reference.
template <class Array>
Array* add_array(vtkFieldData* data, const char* name, std::size_t tuples, int components = 1) {
  vtkNew<Array> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(vtk_id(tuples));
  data->AddArray(a);
  return a.GetPointer();
}

/// Field data of a frame: TimeValue (what ParaView's file-series readers take as the time),
/// step and deflection.
void add_time(vtkDataObject* grid, double t, std::uint64_t step, double deflection);

/// Writes `grid` to path.tmp with the project's writer settings, then renames it onto
/// `path`, so that a reader never sees a half-written file under the final name.
void write_vtu_atomic(vtkUnstructuredGrid* grid, const std::filesystem::path& path,
                      const VtuOptions& options);

/// A ParaView collection: <VTKFile type="Collection"> with one <DataSet timestep= file=>
/// per entry. Times are written in the shortest form that reads back to the same double.
std::string pvd_text(std::span<const SeriesEntry> entries);

/// The ParaView file-series index (≥ 5.5): {"file-series-version": "1.0", "files": [...]}.
std::string series_text(std::span<const SeriesEntry> entries);

}  // namespace crackle::io::detail
