// io::VtuSeries: frames read back with VTK's reader; .pvd and .vtu.series indices.
#include <vtkCellType.h>
#include <vtkIdList.h>
#include <vtkPoints.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "io/vtk_fixture.hpp"
#include "io/vtk_series.hpp"

namespace crackle::io::testing {
namespace {

std::vector<vtkIdType> cell_points(vtkUnstructuredGrid* grid, vtkIdType c) {
  vtkNew<vtkIdList> ids;
  grid->GetCellPoints(c, ids);
  std::vector<vtkIdType> out;
  for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) out.push_back(ids->GetId(k));
  return out;
}

void expect_point(vtkUnstructuredGrid* grid, vtkIdType p, const Vec2& expected) {
  double x[3];
  grid->GetPoint(p, x);
  EXPECT_EQ(x[0], expected.x()) << "point " << p;
  EXPECT_EQ(x[1], expected.y()) << "point " << p;
  EXPECT_EQ(x[2], 0.0) << "point " << p;
}

/// The frames of a .pvd: (timestep, file) of every DataSet, after checking the structure.
std::vector<std::pair<double, std::string>> read_pvd(const fs::path& path) {
  std::vector<std::pair<double, std::string>> out;
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(path.c_str());
  EXPECT_EQ(parser->Parse(), 1) << path << " is not well-formed XML";
  vtkXMLDataElement* root = parser->GetRootElement();
  if (root == nullptr) return out;
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  EXPECT_NE(collection, nullptr);
  if (collection == nullptr) return out;
  for (int k = 0; k < collection->GetNumberOfNestedElements(); ++k) {
    vtkXMLDataElement* e = collection->GetNestedElement(k);
    EXPECT_STREQ(e->GetName(), "DataSet");
    const char* t = e->GetAttribute("timestep");
    const char* file = e->GetAttribute("file");
    EXPECT_TRUE(t != nullptr && file != nullptr);
    if (t == nullptr || file == nullptr) continue;
    out.emplace_back(std::strtod(t, nullptr), file);
  }
  return out;
}

std::vector<std::pair<double, std::string>> read_series(const fs::path& path) {
  const nlohmann::json doc = nlohmann::json::parse(slurp(path));  // throws if not JSON
  EXPECT_EQ(doc.at("file-series-version"), "1.0");
  std::vector<std::pair<double, std::string>> out;
  for (const auto& f : doc.at("files"))
    out.emplace_back(f.at("time").get<double>(), f.at("name").get<std::string>());
  return out;
}

class VtkSeries : public ::testing::Test {
 protected:
  const TempDir tmp_;
  const model::Specimen sp_ = small_specimen();
  // Three frames: intact, beam 0 broken, beams 0 and 4 broken.
  const std::vector<model::Snapshot> snaps_{small_snapshot(sp_, 0, 0.0),
                                            small_snapshot(sp_, 100, 0.1, {0}),
                                            small_snapshot(sp_, 200, 0.25, {0, 4})};
};

TEST_F(VtkSeries, FrameFilesAndSkippedCracks) {
  VtuSeries series(tmp_.path(), sp_);
  const VtuReport r0 = series.write(snaps_[0]);
  EXPECT_EQ(r0.written.size(), 4U);
  EXPECT_EQ(r0.skipped, (std::vector<std::string>{"cracks"}));
  EXPECT_FALSE(r0.wrote("cracks"));
  const fs::path vtu = tmp_.path() / "vtu";
  for (const char* f :
       {"grains_000000.vtu", "beams_000000.vtu", "plates_000000.vtu", "tip_000000.vtu"})
    EXPECT_TRUE(fs::is_regular_file(vtu / f)) << f;
  EXPECT_FALSE(fs::exists(vtu / "cracks_000000.vtu"));
  EXPECT_FALSE(fs::exists(tmp_.path() / "cracks.pvd"));
  EXPECT_FALSE(fs::exists(tmp_.path() / "cracks.vtu.series"));

  const VtuReport r1 = series.write(snaps_[1]);
  EXPECT_EQ(r1.written.size(), 5U);
  EXPECT_TRUE(r1.skipped.empty());
  EXPECT_TRUE(fs::is_regular_file(vtu / "cracks_000001.vtu"));
  EXPECT_EQ(series.frames(), 2U);
  EXPECT_TRUE(tmp_files(tmp_.path()).empty());
}

TEST_F(VtkSeries, FramesReadBackExactly) {
  VtuSeries series(tmp_.path(), sp_);
  for (const auto& s : snaps_) series.write(s);
  const model::Snapshot& s = snaps_[2];
  const fs::path vtu = tmp_.path() / "vtu";

  auto grains = read_vtu(vtu / "grains_000002.vtu");
  ASSERT_EQ(grains->GetNumberOfCells(), 5);
  EXPECT_EQ(grains->GetPoints()->GetDataType(), VTK_DOUBLE);
  for (std::size_t g = 0; g < sp_.grains.size(); ++g) {
    const vtkIdType c = static_cast<vtkIdType>(g);
    EXPECT_EQ(grains->GetCellType(c), VTK_POLYGON);
    const std::vector<vtkIdType> ids = cell_points(grains, c);
    const std::vector<Vec2> poly = s.polygon(g);  // the renderer's placement
    ASSERT_EQ(ids.size(), poly.size());
    for (std::size_t k = 0; k < ids.size(); ++k) expect_point(grains, ids[k], poly[k]);
    vtkDataArray* v = cell_array(grains, "velocity");
    ASSERT_EQ(v->GetNumberOfComponents(), 3);
    EXPECT_EQ(v->GetDataType(), VTK_FLOAT);
    EXPECT_EQ(v->GetComponent(c, 0), static_cast<double>(static_cast<float>(s.velocity[g].x())));
    EXPECT_EQ(v->GetComponent(c, 1), static_cast<double>(static_cast<float>(s.velocity[g].y())));
    EXPECT_EQ(v->GetComponent(c, 2), 0.0);
    EXPECT_EQ(cell_array(grains, "angle")->GetTuple1(c),
              static_cast<double>(static_cast<float>(s.angle[g])));
    EXPECT_EQ(cell_array(grains, "omega")->GetTuple1(c),
              static_cast<double>(static_cast<float>(s.omega[g])));
    EXPECT_EQ(cell_array(grains, "damage")->GetTuple1(c), static_cast<double>(s.damage[g]));
    EXPECT_EQ(cell_array(grains, "id")->GetTuple1(c), static_cast<double>(g));
  }

  auto beams = read_vtu(vtu / "beams_000002.vtu");
  ASSERT_EQ(beams->GetNumberOfCells(), 5);  // broken beams stay, flagged
  for (std::size_t g = 0; g < sp_.grains.size(); ++g)
    expect_point(beams, static_cast<vtkIdType>(g), s.position[g]);
  for (std::size_t b = 0; b < sp_.beams.size(); ++b) {
    const vtkIdType c = static_cast<vtkIdType>(b);
    EXPECT_EQ(beams->GetCellType(c), VTK_LINE);
    EXPECT_EQ(cell_points(beams, c), (std::vector<vtkIdType>{sp_.beams[b].i, sp_.beams[b].j}));
    EXPECT_EQ(cell_array(beams, "eps")->GetTuple1(c), static_cast<double>(s.eps[b]));
    EXPECT_EQ(cell_array(beams, "theta1")->GetTuple1(c), static_cast<double>(s.theta1[b]));
    EXPECT_EQ(cell_array(beams, "theta2")->GetTuple1(c), static_cast<double>(s.theta2[b]));
    EXPECT_EQ(cell_array(beams, "failure")->GetTuple1(c), static_cast<double>(s.failure[b]));
    EXPECT_EQ(cell_array(beams, "broken")->GetTuple1(c), static_cast<double>(s.broken[b]));
    EXPECT_EQ(cell_array(beams, "break_step")->GetTuple1(c), static_cast<double>(s.break_step[b]));
    EXPECT_EQ(cell_array(beams, "breakable")->GetTuple1(c), sp_.beams[b].breakable ? 1.0 : 0.0);
  }
  EXPECT_EQ(cell_array(beams, "eps")->GetDataType(), VTK_FLOAT);
  EXPECT_EQ(cell_array(beams, "broken")->GetDataType(), VTK_UNSIGNED_CHAR);
  EXPECT_EQ(cell_array(beams, "break_step")->GetDataTypeSize(), 8);
  // Fewer than 50 intact beams: the 98th percentile of |eps| is the largest one.
  float peak = 0.0F;
  for (std::size_t b = 0; b < sp_.beams.size(); ++b)
    if (s.broken[b] == 0) peak = std::max(peak, std::fabs(s.eps[b]));
  EXPECT_EQ(field_array(beams, "eps_range")->GetTuple1(0), static_cast<double>(peak));

  // Cracks: beams 0 and 4, along their shared edges carried with grain i.
  auto cracks = read_vtu(vtu / "cracks_000002.vtu");
  ASSERT_EQ(cracks->GetNumberOfCells(), 2);
  const std::size_t ids[] = {0, 4};
  for (vtkIdType c = 0; c < 2; ++c) {
    const model::Beam& beam = sp_.beams[ids[c]];
    const std::size_t g = beam.i;
    const double co = std::cos(s.angle[g]), si = std::sin(s.angle[g]);
    const Vec2 r = s.position[g];
    const auto carried = [&](const Vec2& p) {
      const Vec2 l = p - sp_.grains[g].centroid;
      return Vec2{r.x() + co * l.x() - si * l.y(), r.y() + si * l.x() + co * l.y()};
    };
    EXPECT_EQ(cracks->GetCellType(c), VTK_LINE);
    const std::vector<vtkIdType> pts = cell_points(cracks, c);
    ASSERT_EQ(pts.size(), 2U);
    expect_point(cracks, pts[0], carried(beam.edge_a));
    expect_point(cracks, pts[1], carried(beam.edge_b));
    EXPECT_EQ(cell_array(cracks, "id")->GetTuple1(c), static_cast<double>(ids[c]));
    EXPECT_EQ(cell_array(cracks, "break_step")->GetTuple1(c),
              static_cast<double>(s.break_step[ids[c]]));
    EXPECT_EQ(cell_array(cracks, "y_weak")->GetTuple1(c), beam.y_weak);
  }

  auto plates = read_vtu(vtu / "plates_000002.vtu");
  ASSERT_EQ(plates->GetNumberOfCells(), 3);
  for (std::size_t p = 0; p < 3; ++p) {
    const std::vector<vtkIdType> pts = cell_points(plates, static_cast<vtkIdType>(p));
    const std::vector<Vec2> corners = s.plate_polygon(p);
    ASSERT_EQ(pts.size(), corners.size());
    for (std::size_t k = 0; k < pts.size(); ++k) expect_point(plates, pts[k], corners[k]);
  }

  auto tip = read_vtu(vtu / "tip_000002.vtu");
  ASSERT_EQ(tip->GetNumberOfCells(), 1);
  EXPECT_EQ(tip->GetCellType(0), VTK_VERTEX);
  expect_point(tip, 0, {sp_.weak_line_x, s.tip_y});
  EXPECT_EQ(cell_array(tip, "tip_y")->GetTuple1(0), s.tip_y);
  EXPECT_EQ(cell_array(tip, "fpz_top_y")->GetTuple1(0), s.fpz_top_y);
  EXPECT_EQ(cell_array(tip, "tip_rank")->GetTuple1(0), s.tip_rank);

  // TimeValue (and step, deflection) in every file of every frame.
  for (std::size_t k = 0; k < snaps_.size(); ++k)
    for (const std::string_view set : series_sets) {
      const fs::path f = vtu / concat(set, "_00000", std::to_string(k), ".vtu");
      if (set == "cracks" && k == 0) continue;
      auto grid = read_vtu(f);
      vtkDataArray* t = field_array(grid, "TimeValue");
      ASSERT_NE(t, nullptr) << f;
      EXPECT_EQ(t->GetDataType(), VTK_DOUBLE);
      EXPECT_EQ(t->GetTuple1(0), snaps_[k].t) << f;
      EXPECT_EQ(field_array(grid, "step")->GetTuple1(0), static_cast<double>(snaps_[k].step));
      EXPECT_EQ(field_array(grid, "deflection")->GetTuple1(0), snaps_[k].deflection);
    }
}

TEST_F(VtkSeries, IndicesListEveryFrameAfterEachWrite) {
  VtuSeries series(tmp_.path(), sp_);
  for (std::size_t k = 0; k < snaps_.size(); ++k) {
    series.write(snaps_[k]);
    // After every frame, each index names exactly the frames so far, and they exist.
    for (const std::string_view set : series_sets) {
      const std::size_t expected = set == "cracks" ? k : k + 1;  // no cracks in frame 0
      const fs::path pvd = tmp_.path() / concat(set, ".pvd");
      const fs::path json = tmp_.path() / concat(set, ".vtu.series");
      if (expected == 0) {
        EXPECT_FALSE(fs::exists(pvd));
        EXPECT_FALSE(fs::exists(json));
        continue;
      }
      const auto frames = read_pvd(pvd);
      const auto files = read_series(json);
      ASSERT_EQ(frames.size(), expected) << pvd;
      EXPECT_EQ(files, frames) << json;
      for (std::size_t e = 0; e < frames.size(); ++e) {
        const std::size_t frame = set == "cracks" ? e + 1 : e;
        EXPECT_EQ(frames[e].first, snaps_[frame].t);  // exact round trip of the time
        EXPECT_EQ(frames[e].second, concat("vtu/", set, "_00000", std::to_string(frame), ".vtu"));
        EXPECT_TRUE(fs::is_regular_file(tmp_.path() / frames[e].second)) << frames[e].second;
      }
    }
  }
  EXPECT_TRUE(tmp_files(tmp_.path()).empty());
}

TEST_F(VtkSeries, TimesKeepFullPrecisionInIndices) {
  VtuSeries series(tmp_.path(), sp_);
  model::Snapshot s = snaps_[0];
  s.t = 0.1 + 0.2;  // 0.30000000000000004
  series.write(s);
  s.t = 1e-300 / 3.0;
  series.write(s);
  const auto frames = read_pvd(tmp_.path() / "grains.pvd");
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].first, 0.1 + 0.2);
  EXPECT_EQ(frames[1].first, 1e-300 / 3.0);
  EXPECT_EQ(read_series(tmp_.path() / "grains.vtu.series"), frames);
}

TEST_F(VtkSeries, AnEarlierRunsIndicesAreRemoved) {
  {
    VtuSeries first(tmp_.path(), sp_);
    for (const auto& s : snaps_) first.write(s);
  }
  ASSERT_TRUE(fs::exists(tmp_.path() / "cracks.pvd"));
  VtuSeries second(tmp_.path(), sp_);
  for (const std::string_view set : series_sets) {
    EXPECT_FALSE(fs::exists(tmp_.path() / concat(set, ".pvd"))) << set;
    EXPECT_FALSE(fs::exists(tmp_.path() / concat(set, ".vtu.series"))) << set;
  }
  second.write(snaps_[0]);
  EXPECT_EQ(read_pvd(tmp_.path() / "grains.pvd").size(), 1U);
  EXPECT_FALSE(fs::exists(tmp_.path() / "cracks.pvd"));  // no break yet in this run
}

TEST_F(VtkSeries, MismatchedSnapshotThrowsAndWritesNothing) {
  VtuSeries series(tmp_.path(), sp_);
  model::Snapshot s = snaps_[1];
  s.eps.pop_back();
  EXPECT_THROW(series.write(s), std::invalid_argument);
  EXPECT_EQ(series.frames(), 0U);
  EXPECT_TRUE(fs::is_empty(tmp_.path() / "vtu"));
  EXPECT_FALSE(fs::exists(tmp_.path() / "grains.pvd"));
}

}  // namespace
}  // namespace crackle::io::testing
