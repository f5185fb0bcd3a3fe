#include "io/vtk_grid.hpp"

#include "io/output_dir.hpp"

#include <fmt/format.h>
#include <fmt/std.h>
#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPoints.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>

namespace crackle::io::detail {

namespace {

vtkSmartPointer<vtkPoints> points_xy(std::span<const Vec2> xy) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();  // geometry stays Float64 in every file
  points->SetNumberOfPoints(vtk_id(xy.size()));
  for (std::size_t k = 0; k < xy.size(); ++k)
    points->SetPoint(vtk_id(k), xy[k].x(), xy[k].y(), 0.0);
  return points;
}

/// Grid of cells of one type; cell c spans point ids connectivity[offsets[c] .. offsets[c+1]).
vtkSmartPointer<vtkUnstructuredGrid> make_grid(std::span<const Vec2> xy, int cell_type,
                                               std::span<const vtkIdType> offsets,
                                               std::span<const vtkIdType> connectivity) {
  vtkNew<vtkIdTypeArray> off, conn;
  off->SetNumberOfValues(vtk_id(offsets.size()));
  for (std::size_t k = 0; k < offsets.size(); ++k) off->SetValue(vtk_id(k), offsets[k]);
  conn->SetNumberOfValues(vtk_id(connectivity.size()));
  for (std::size_t k = 0; k < connectivity.size(); ++k) conn->SetValue(vtk_id(k), connectivity[k]);
  vtkNew<vtkCellArray> cells;
  cells->SetData(off, conn);
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(points_xy(xy));
  grid->SetCells(cell_type, cells);
  return grid;
}

/// Polygons each owning consecutive points: offsets are the running vertex counts.
vtkSmartPointer<vtkUnstructuredGrid> polygon_grid(const std::vector<Vec2>& xy,
                                                  const std::vector<vtkIdType>& offsets) {
  std::vector<vtkIdType> conn(xy.size());
  for (std::size_t k = 0; k < conn.size(); ++k) conn[k] = vtk_id(k);
  return make_grid(xy, VTK_POLYGON, offsets, conn);
}

}  // namespace

vtkSmartPointer<vtkUnstructuredGrid> grain_grid(const model::Specimen& specimen,
                                                std::span<const Vec2> position,
                                                std::span<const double> angle) {
  std::vector<Vec2> xy;
  xy.reserve(specimen.vertices.size());
  std::vector<vtkIdType> offsets{0};
  offsets.reserve(specimen.grains.size() + 1);
  for (std::size_t g = 0; g < specimen.grains.size(); ++g) {
    const model::Grain& grain = specimen.grains[g];
    if (std::size_t{grain.first_vertex} + grain.n_vertices > specimen.vertices.size())
      throw std::invalid_argument(
          fmt::format("grain {}: vertices [{}, +{}) lie outside Specimen::vertices (size {})", g,
                      grain.first_vertex, grain.n_vertices, specimen.vertices.size()));
    const double c = std::cos(angle[g]), s = std::sin(angle[g]);
    for (const Vec2& v : specimen.local_vertices(g)) xy.push_back(place(position[g], c, s, v));
    offsets.push_back(vtk_id(xy.size()));
  }
  return polygon_grid(xy, offsets);
}

vtkSmartPointer<vtkUnstructuredGrid> beam_grid(const model::Specimen& specimen,
                                               std::span<const Vec2> centre) {
  std::vector<vtkIdType> offsets(specimen.beams.size() + 1), conn;
  conn.reserve(2 * specimen.beams.size());
  for (std::size_t b = 0; b < specimen.beams.size(); ++b) {
    const model::Beam& beam = specimen.beams[b];
    if (beam.i >= centre.size() || beam.j >= centre.size())
      throw std::invalid_argument(fmt::format("beam {} joins grains {} and {}, but there are {}", b,
                                              beam.i, beam.j, centre.size()));
    offsets[b] = vtk_id(2 * b);
    conn.push_back(vtkIdType{beam.i});
    conn.push_back(vtkIdType{beam.j});
  }
  offsets.back() = vtk_id(conn.size());
  return make_grid(centre, VTK_LINE, offsets, conn);
}

vtkSmartPointer<vtkUnstructuredGrid> plate_grid(const model::Specimen& specimen,
                                                std::span<const Vec2> centre) {
  std::vector<Vec2> xy;
  std::vector<vtkIdType> offsets{0};
  for (std::size_t p = 0; p < specimen.plates.size(); ++p) {
    model::Plate moved = specimen.plates[p];
    moved.centre = centre[p];
    for (const Vec2& v : moved.corners()) xy.push_back(v);
    offsets.push_back(vtk_id(xy.size()));
  }
  return polygon_grid(xy, offsets);
}

vtkSmartPointer<vtkUnstructuredGrid> segment_grid(std::span<const Vec2> end_points) {
  const std::size_t n = end_points.size() / 2;
  std::vector<vtkIdType> offsets(n + 1), conn(2 * n);
  for (std::size_t k = 0; k <= n; ++k) offsets[k] = vtk_id(2 * k);
  for (std::size_t k = 0; k < conn.size(); ++k) conn[k] = vtk_id(k);
  return make_grid(end_points.first(2 * n), VTK_LINE, offsets, conn);
}

vtkSmartPointer<vtkUnstructuredGrid> vertex_grid(std::span<const Vec2> points) {
  std::vector<vtkIdType> offsets(points.size() + 1), conn(points.size());
  for (std::size_t k = 0; k <= points.size(); ++k) offsets[k] = vtk_id(k);
  for (std::size_t k = 0; k < conn.size(); ++k) conn[k] = vtk_id(k);
  return make_grid(points, VTK_VERTEX, offsets, conn);
}

void add_time(vtkDataObject* grid, double t, std::uint64_t step, double deflection) {
  vtkFieldData* fd = grid->GetFieldData();
  add_array<vtkDoubleArray>(fd, "TimeValue", 1)->SetValue(0, t);
  add_array<vtkTypeInt64Array>(fd, "step", 1)->SetValue(0, static_cast<vtkTypeInt64>(step));
  add_array<vtkDoubleArray>(fd, "deflection", 1)->SetValue(0, deflection);
}

void write_vtu_atomic(vtkUnstructuredGrid* grid, const std::filesystem::path& path,
                      const VtuOptions& options) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(tmp.c_str());
  if (options.layout == VtuLayout::appended_raw) {
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();  // raw bytes after <AppendedData>, no base64
  } else {
    writer->SetDataModeToBinary();  // base64 inside each <DataArray>
  }
  writer->SetHeaderTypeToUInt64();
  writer->SetIdTypeToInt64();
  switch (options.compression) {
    case VtuCompression::none:
      writer->SetCompressorTypeToNone();
      break;
    case VtuCompression::zlib:
      writer->SetCompressorTypeToZLib();
      break;
    case VtuCompression::lz4:
      writer->SetCompressorTypeToLZ4();
      break;
  }
  if (options.level > 0 && options.compression != VtuCompression::none)
    writer->SetCompressionLevel(options.level);
  if (writer->Write() != 1 || writer->GetErrorCode() != 0) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(
        fmt::format("cannot write {} (VTK error code {})", path, writer->GetErrorCode()));
  }
  // rename(2) replaces the target atomically on one file system.
  std::filesystem::rename(tmp, path);
}

namespace {

std::string xml_escaped(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

}  // namespace

std::string pvd_text(std::span<const SeriesEntry> entries) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  // fmt's "{}" for a double is the shortest string that parses back to the same value.
  for (const SeriesEntry& e : entries)
    out += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", e.time,
                       xml_escaped(e.file));
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

std::string series_text(std::span<const SeriesEntry> entries) {
  nlohmann::json files = nlohmann::json::array();
  for (const SeriesEntry& e : entries) files.push_back({{"name", e.file}, {"time", e.time}});
  const nlohmann::json doc = {{"file-series-version", "1.0"}, {"files", files}};
  return doc.dump(2) + "\n";
}

}  // namespace crackle::io::detail

namespace crackle::io {

VtuOptions vtu_options(std::string_view layout, std::string_view compression) {
  VtuOptions o;
  if (layout == "inline")
    o.layout = VtuLayout::inline_binary;
  else if (layout == "appended")
    o.layout = VtuLayout::appended_raw;
  else
    throw std::invalid_argument(fmt::format("VTU layout '{}': expected inline or appended", layout));
  if (compression == "zlib")
    o.compression = VtuCompression::zlib;
  else if (compression == "lz4")
    o.compression = VtuCompression::lz4;
  else if (compression == "none")
    o.compression = VtuCompression::none;
  else
    throw std::invalid_argument(
        fmt::format("VTU compression '{}': expected zlib, lz4 or none", compression));
  return o;
}

}  // namespace crackle::io
