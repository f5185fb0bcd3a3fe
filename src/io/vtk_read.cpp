#include "io/vtk_read.hpp"

#include <fmt/format.h>
#include <fmt/std.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkAOSDataArrayTemplate.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>

namespace crackle::io {

namespace {

namespace fs = std::filesystem;
using geometry::Vec2;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", file));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string xml_unescaped(std::string_view s) {
  static constexpr std::pair<std::string_view, char> entities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  out.reserve(s.size());
  for (std::size_t k = 0; k < s.size();) {
    bool replaced = false;
    if (s[k] == '&')
      for (const auto& [name, ch] : entities)
        if (s.substr(k, name.size()) == name) {
          out += ch;
          k += name.size();
          replaced = true;
          break;
        }
    if (!replaced) out += s[k++];
  }
  return out;
}

/// The value of attribute `name` in the tag text `tag` (between '<' and '>'), if present.
std::optional<std::string> attribute(std::string_view tag, std::string_view name) {
  for (std::size_t pos = 0; (pos = tag.find(name, pos)) != std::string_view::npos; pos += name.size()) {
    const bool starts_word = pos > 0 && (tag[pos - 1] == ' ' || tag[pos - 1] == '\t' || tag[pos - 1] == '\n' || tag[pos - 1] == '\r');
    std::size_t k = pos + name.size();
    while (k < tag.size() && tag[k] == ' ') ++k;
    if (!starts_word || k >= tag.size() || tag[k] != '=') continue;
    ++k;
    while (k < tag.size() && tag[k] == ' ') ++k;
    if (k >= tag.size() || (tag[k] != '"' && tag[k] != '\'')) continue;
    const char quote = tag[k];
    const std::size_t end = tag.find(quote, k + 1);
    if (end == std::string_view::npos) return std::nullopt;
    return xml_unescaped(tag.substr(k + 1, end - k - 1));
  }
  return std::nullopt;
}

std::vector<SeriesEntry> parse_pvd(const fs::path& file) {
  const std::string text = slurp(file);
  if (text.find("<Collection") == std::string::npos)
    throw std::runtime_error(fmt::format("{}: not a ParaView collection (no <Collection>)", file));
  std::vector<SeriesEntry> out;
  for (std::size_t pos = 0; (pos = text.find("<DataSet", pos)) != std::string::npos;) {
    const std::size_t end = text.find('>', pos);
    if (end == std::string::npos) throw std::runtime_error(fmt::format("{}: unterminated <DataSet", file));
    const std::string_view tag(text.data() + pos, end - pos);
    const auto name = attribute(tag, "file");
    const auto time = attribute(tag, "timestep");
    if (!name || name->empty())
      throw std::runtime_error(fmt::format("{}: <DataSet> #{} has no file attribute", file, out.size()));
    SeriesEntry e;
    e.file = *name;
    if (time) {
      try {
        e.time = std::stod(*time);
      } catch (const std::exception&) {
        throw std::runtime_error(fmt::format("{}: <DataSet> #{}: timestep '{}' is not a number", file, out.size(), *time));
      }
    }
    out.push_back(std::move(e));
    pos = end;
  }
  return out;
}

std::vector<SeriesEntry> parse_series(const fs::path& file) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(slurp(file));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON ({})", file, e.what()));
  }
  if (!doc.is_object() || !doc.contains("files") || !doc["files"].is_array())
    throw std::runtime_error(fmt::format("{}: no \"files\" array (not a .vtu.series index)", file));
  std::vector<SeriesEntry> out;
  for (const auto& f : doc["files"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string())
      throw std::runtime_error(fmt::format("{}: entry #{} has no \"name\"", file, out.size()));
    SeriesEntry e;
    e.file = f["name"].get<std::string>();
    if (f.contains("time") && f["time"].is_number()) e.time = f["time"].get<double>();
    out.push_back(std::move(e));
  }
  return out;
}

// ------------------------------------------------------------------ one VTU file

/// One file of a frame, read and checked.
class Piece {
 public:
  Piece(fs::path file, std::string_view what) : file_(std::move(file)) {
    if (!fs::is_regular_file(file_))
      throw std::runtime_error(fmt::format("{}: missing ({} of the frame)", file_, what));
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    if (reader->CanReadFile(file_.c_str()) == 0)
      throw std::runtime_error(fmt::format("{}: not a readable VTK UnstructuredGrid file", file_));
    reader->SetFileName(file_.c_str());
    reader->Update();
    if (reader->GetErrorCode() != 0 || reader->GetOutput() == nullptr)
      throw std::runtime_error(fmt::format("{}: cannot read (VTK error code {})", file_, reader->GetErrorCode()));
    grid_ = reader->GetOutput();
  }

  [[nodiscard]] const fs::path& file() const { return file_; }
  [[nodiscard]] vtkUnstructuredGrid* grid() const { return grid_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(fmt::format("{}: {}", file_, what));
  }

  void expect_cells(std::size_t n, const char* of) const {
    const auto have = static_cast<std::size_t>(grid_->GetNumberOfCells());
    if (have != n)
      fail(fmt::format("{} cells, the specimen has {} {} (was the run made from another scene, or was its "
                       "scene.toml edited?)", have, n, of));
  }
  void expect_points(std::size_t n, const char* of) const {
    const auto have = static_cast<std::size_t>(grid_->GetNumberOfPoints());
    if (have != n) fail(fmt::format("{} points, the specimen has {} {}", have, n, of));
  }

  /// A cell or field array of values of exactly type T (Float32 = float, Int64 = vtkTypeInt64,
  /// ...), `tuples` × `components`. The readers return the generic AOS arrays
  /// (vtkLongLongArray for Int64, ...), so the check is by value type, not by class.
  template <class T>
  vtkAOSDataArrayTemplate<T>* array(vtkFieldData* data, const char* name, std::size_t tuples, int components,
                                    const char* type) const {
    vtkAbstractArray* raw = data->GetAbstractArray(name);
    if (raw == nullptr) fail(fmt::format("no array '{}'", name));
    auto* a = vtkArrayDownCast<vtkAOSDataArrayTemplate<T>>(raw);
    if (a == nullptr) fail(fmt::format("array '{}' is {}, expected {}", name, raw->GetDataTypeAsString(), type));
    if (a->GetNumberOfComponents() != components || static_cast<std::size_t>(a->GetNumberOfTuples()) != tuples)
      fail(fmt::format("array '{}' has {} × {} values, expected {} × {}", name, a->GetNumberOfTuples(),
                       a->GetNumberOfComponents(), tuples, components));
    return a;
  }
  template <class T>
  vtkAOSDataArrayTemplate<T>* cell_array(const char* name, std::size_t tuples, const char* type,
                                         int components = 1) const {
    return array<T>(grid_->GetCellData(), name, tuples, components, type);
  }

  /// step, TimeValue and deflection of the field data.
  struct Stamp {
    std::int64_t step = 0;
    double t = 0.0, deflection = 0.0;
  };
  [[nodiscard]] Stamp stamp() const {
    vtkFieldData* fd = grid_->GetFieldData();
    Stamp s;
    s.t = array<double>(fd, "TimeValue", 1, 1, "Float64")->GetValue(0);
    s.step = array<vtkTypeInt64>(fd, "step", 1, 1, "Int64")->GetValue(0);
    s.deflection = array<double>(fd, "deflection", 1, 1, "Float64")->GetValue(0);
    return s;
  }

  [[nodiscard]] Vec2 point(vtkIdType id) const {
    double p[3];
    grid_->GetPoints()->GetPoint(id, p);
    return {p[0], p[1]};
  }

 private:
  fs::path file_;
  vtkSmartPointer<vtkUnstructuredGrid> grid_;
};

void check_stamp(const Piece& piece, const Piece::Stamp& ref, const Piece& ref_piece) {
  const Piece::Stamp s = piece.stamp();
  if (s.step != ref.step || s.t != ref.t)
    piece.fail(fmt::format("step {} at t = {}, but {} has step {} at t = {} (files of different frames)", s.step,
                           s.t, ref_piece.file().filename(), ref.step, ref.t));
}

/// Points of cell c, which must be of `type` with `n` points.
void cell_points(const Piece& piece, vtkIdType c, int type, std::size_t n, vtkIdList* ids, const char* what) {
  if (piece.grid()->GetCellType(c) != type)
    piece.fail(fmt::format("cell {} has VTK cell type {}, expected {} ({})", c, piece.grid()->GetCellType(c), type, what));
  piece.grid()->GetCellPoints(c, ids);
  if (static_cast<std::size_t>(ids->GetNumberOfIds()) != n)
    piece.fail(fmt::format("cell {} has {} points, the specimen's {} has {}", c, ids->GetNumberOfIds(), what, n));
}

/// The rigid placement (r, φ) that maps the local vertices onto `world` (same order).
struct RigidFit {
  Vec2 r{0.0, 0.0};
  double angle = 0.0;
  double residual = 0.0;  ///< max |world_k - (r + R(φ) local_k)|
};

RigidFit fit_rigid(std::span<const Vec2> local, std::span<const Vec2> world, double angle_hint) {
  const double n = static_cast<double>(local.size());
  Vec2 lm{0.0, 0.0}, wm{0.0, 0.0};
  for (std::size_t k = 0; k < local.size(); ++k) {
    lm += local[k];
    wm += world[k];
  }
  lm /= n;
  wm /= n;
  double sn = 0.0, cs = 0.0;
  for (std::size_t k = 0; k < local.size(); ++k) {
    const Vec2 a = local[k] - lm, b = world[k] - wm;
    sn += a.x() * b.y() - a.y() * b.x();
    cs += a.x() * b.x() + a.y() * b.y();
  }
  RigidFit fit;
  const double phi0 = std::atan2(sn, cs);
  const double two_pi = 2.0 * std::numbers::pi;
  fit.angle = phi0 + two_pi * std::round((angle_hint - phi0) / two_pi);
  const double c = std::cos(fit.angle), s = std::sin(fit.angle);
  fit.r = {wm.x() - (c * lm.x() - s * lm.y()), wm.y() - (s * lm.x() + c * lm.y())};
  for (std::size_t k = 0; k < local.size(); ++k) {
    const Vec2 p{fit.r.x() + c * local[k].x() - s * local[k].y(), fit.r.y() + s * local[k].x() + c * local[k].y()};
    fit.residual = std::max(fit.residual, (p - world[k]).norm());
  }
  return fit;
}

}  // namespace

std::vector<SeriesEntry> read_series_index(const fs::path& run_dir, std::string_view set) {
  const std::string stem(set);
  if (const fs::path series = run_dir / (stem + ".vtu.series"); fs::exists(series)) return parse_series(series);
  if (const fs::path pvd = run_dir / (stem + ".pvd"); fs::exists(pvd)) return parse_pvd(pvd);
  return {};
}

std::size_t count_frames(const fs::path& run_dir) { return read_series_index(run_dir, "grains").size(); }

model::Snapshot read_snapshot(const fs::path& run_dir, std::size_t frame, const model::Specimen& sp) {
  const std::vector<SeriesEntry> index = read_series_index(run_dir, "grains");
  if (index.empty())
    throw std::runtime_error(fmt::format("{}: no VTU time series (grains.vtu.series / grains.pvd)", run_dir));
  if (frame >= index.size())
    throw std::runtime_error(fmt::format("{}: frame {} asked for, the series has {} frames", run_dir, frame, index.size()));

  // Frame files share the suffix: vtu/grains_000007.vtu → vtu/beams_000007.vtu, ...
  const fs::path grains_file = run_dir / index[frame].file;
  const std::string grains_name = grains_file.filename().string();
  if (!grains_name.starts_with("grains"))
    throw std::runtime_error(fmt::format("{}: entry {} names '{}', not a grains file", run_dir / "grains.vtu.series",
                                         frame, index[frame].file));
  const std::string suffix = grains_name.substr(std::string_view("grains").size());
  const auto set_file = [&](std::string_view set) { return grains_file.parent_path() / (std::string(set) + suffix); };

  const std::size_t ng = sp.grains.size(), nb = sp.beams.size(), np = sp.plates.size();
  model::Snapshot s;
  s.specimen = &sp;

  // ---- grains: polygons, velocity, angle, omega, damage
  const Piece grains(grains_file, "grains");
  const Piece::Stamp stamp = grains.stamp();
  if (stamp.step < 0) grains.fail(fmt::format("negative step {}", stamp.step));
  s.step = static_cast<std::uint64_t>(stamp.step);
  s.t = stamp.t;
  s.deflection = stamp.deflection;
  grains.expect_cells(ng, "grains");
  grains.expect_points(sp.vertices.size(), "grain vertices");
  auto* velocity = grains.cell_array<float>("velocity", ng, "Float32", 3);
  auto* angle = grains.cell_array<float>("angle", ng, "Float32");
  auto* omega = grains.cell_array<float>("omega", ng, "Float32");
  auto* damage = grains.cell_array<float>("damage", ng, "Float32");

  std::unique_ptr<Piece> beams;
  if (nb > 0) {
    beams = std::make_unique<Piece>(set_file("beams"), "beams");
    check_stamp(*beams, stamp, grains);
    beams->expect_cells(nb, "beams");
    beams->expect_points(ng, "grains (point g = centre of grain g)");
  }

  s.position.resize(ng);
  s.angle.resize(ng);
  s.velocity.resize(ng);
  s.omega.resize(ng);
  s.damage.resize(ng);
  vtkNew<vtkIdList> ids;
  std::vector<Vec2> world;
  for (std::size_t g = 0; g < ng; ++g) {
    const auto c = static_cast<vtkIdType>(g);
    const auto local = sp.local_vertices(g);
    cell_points(grains, c, VTK_POLYGON, local.size(), ids, "grain");
    world.clear();
    double extent = 0.0;
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) world.push_back(grains.point(ids->GetId(k)));
    for (const Vec2& v : local) extent = std::max(extent, v.norm());
    const double hint = static_cast<double>(angle->GetValue(c));
    const RigidFit fit = fit_rigid(local, world, hint);
    const Vec2 r = beams ? beams->point(c) : fit.r;
    // Round-off of the written points is ~1e-16 × |coordinates|; a different specimen is off by
    // a sizeable part of a grain.
    const double tol = 1e-9 * (1.0 + extent + r.norm());
    if (fit.residual > tol || (fit.r - r).norm() > tol)
      grains.fail(fmt::format("grain {}'s polygon is not a rigid motion of the specimen's grain {} (residual {:.3g}, "
                              "centre off by {:.3g} l_p): the run was made from another specimen",
                              g, g, fit.residual, (fit.r - r).norm()));
    if (std::fabs(fit.angle - hint) > 1e-5 * (1.0 + std::fabs(hint)))
      grains.fail(fmt::format("grain {}: polygon turned by {} rad, but its angle array says {}", g, fit.angle, hint));
    s.position[g] = r;
    s.angle[g] = fit.angle;
    s.velocity[g] = {static_cast<double>(velocity->GetTypedComponent(c, 0)),
                     static_cast<double>(velocity->GetTypedComponent(c, 1))};
    s.omega[g] = static_cast<double>(omega->GetValue(c));
    s.damage[g] = damage->GetValue(c);
  }

  // ---- beams
  s.eps.resize(nb);
  s.theta1.resize(nb);
  s.theta2.resize(nb);
  s.failure.resize(nb);
  s.broken.resize(nb);
  s.break_step.resize(nb);
  if (beams) {
    auto* eps = beams->cell_array<float>("eps", nb, "Float32");
    auto* theta1 = beams->cell_array<float>("theta1", nb, "Float32");
    auto* theta2 = beams->cell_array<float>("theta2", nb, "Float32");
    auto* failure = beams->cell_array<float>("failure", nb, "Float32");
    auto* broken = beams->cell_array<vtkTypeUInt8>("broken", nb, "UInt8");
    auto* break_step = beams->cell_array<vtkTypeInt64>("break_step", nb, "Int64");
    for (std::size_t b = 0; b < nb; ++b) {
      const auto c = static_cast<vtkIdType>(b);
      cell_points(*beams, c, VTK_LINE, 2, ids, "beam");
      if (ids->GetId(0) != static_cast<vtkIdType>(sp.beams[b].i) || ids->GetId(1) != static_cast<vtkIdType>(sp.beams[b].j))
        beams->fail(fmt::format("beam {} joins points {} and {}, the specimen's joins grains {} and {}", b,
                                ids->GetId(0), ids->GetId(1), sp.beams[b].i, sp.beams[b].j));
      s.eps[b] = eps->GetValue(c);
      s.theta1[b] = theta1->GetValue(c);
      s.theta2[b] = theta2->GetValue(c);
      s.failure[b] = failure->GetValue(c);
      s.broken[b] = broken->GetValue(c) != 0 ? 1 : 0;
      s.break_step[b] = break_step->GetValue(c);
    }
  }

  // ---- plates
  s.plate_centre.resize(np);
  if (np > 0) {
    const Piece plates(set_file("plates"), "plates");
    check_stamp(plates, stamp, grains);
    plates.expect_cells(np, "plates");
    for (std::size_t p = 0; p < np; ++p) {
      const auto c = static_cast<vtkIdType>(p);
      cell_points(plates, c, VTK_POLYGON, 4, ids, "plate");
      Vec2 sum{0.0, 0.0};
      for (vtkIdType k = 0; k < 4; ++k) sum += plates.point(ids->GetId(k));
      s.plate_centre[p] = sum / 4.0;
    }
  }

  // ---- crack tip
  const Piece tip(set_file("tip"), "crack tip");
  check_stamp(tip, stamp, grains);
  tip.expect_cells(1, "crack-tip marker");
  s.tip_y = tip.cell_array<double>("tip_y", 1, "Float64")->GetValue(0);
  s.fpz_top_y = tip.cell_array<double>("fpz_top_y", 1, "Float64")->GetValue(0);
  s.tip_rank = tip.cell_array<vtkTypeInt32>("tip_rank", 1, "Int32")->GetValue(0);
  if (s.tip_rank < -1 || (s.tip_rank >= 0 && static_cast<std::size_t>(s.tip_rank) >= sp.breakable.size()))
    tip.fail(fmt::format("tip_rank {} outside [-1, {})", s.tip_rank, sp.breakable.size()));
  return s;
}

}  // namespace crackle::io
