// io::write_specimen_vtu: the files read back with VTK's reader give the specimen exactly.
#include <algorithm>
#include <vtkCellType.h>
#include <vtkIdList.h>
#include <vtkPoints.h>

#include "io/vtk_fixture.hpp"
#include "io/vtk_specimen.hpp"

namespace crackle::io::testing {
namespace {

bool is_int64(const vtkDataArray* a) {
  return a->GetDataTypeSize() == 8 && a->GetDataType() != VTK_DOUBLE;
}

/// Point ids of cell c.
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

TEST(VtkSpecimen, GrainsReadBackExactly) {
  const TempDir tmp;
  const model::Specimen sp = small_specimen();
  const VtuReport report = write_specimen_vtu(sp, tmp.path());
  ASSERT_EQ(report.written.size(), 3U);
  EXPECT_TRUE(report.skipped.empty());
  EXPECT_TRUE(report.wrote("grains") && report.wrote("beams") && report.wrote("plates"));

  auto grid = read_vtu(tmp.path() / "grains.vtu");
  ASSERT_EQ(grid->GetNumberOfCells(), 5);
  EXPECT_EQ(grid->GetNumberOfPoints(), 4 * 4 + 6);
  EXPECT_EQ(grid->GetPoints()->GetDataType(), VTK_DOUBLE);
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    const vtkIdType c = static_cast<vtkIdType>(g);
    EXPECT_EQ(grid->GetCellType(c), VTK_POLYGON);
    const std::vector<vtkIdType> ids = cell_points(grid, c);
    const std::vector<Vec2> expected = sp.initial_polygon(g);
    ASSERT_EQ(ids.size(), expected.size());
    for (std::size_t k = 0; k < ids.size(); ++k) expect_point(grid, ids[k], expected[k]);
  }
  vtkDataArray* id = cell_array(grid, "id");
  vtkDataArray* area = cell_array(grid, "area");
  vtkDataArray* mass = cell_array(grid, "mass");
  vtkDataArray* inertia = cell_array(grid, "inertia");
  vtkDataArray* boundary = cell_array(grid, "boundary");
  ASSERT_TRUE(id && area && mass && inertia && boundary);
  EXPECT_TRUE(is_int64(id));
  EXPECT_EQ(area->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(mass->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(inertia->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(boundary->GetDataType(), VTK_UNSIGNED_CHAR);
  for (std::size_t g = 0; g < sp.grains.size(); ++g) {
    const vtkIdType c = static_cast<vtkIdType>(g);
    EXPECT_EQ(id->GetTuple1(c), static_cast<double>(g));
    EXPECT_EQ(area->GetTuple1(c), sp.grains[g].area);
    EXPECT_EQ(mass->GetTuple1(c), sp.grains[g].mass);
    EXPECT_EQ(inertia->GetTuple1(c), sp.grains[g].inertia);
    EXPECT_EQ(boundary->GetTuple1(c), sp.grains[g].on_boundary ? 1.0 : 0.0);
  }
  EXPECT_EQ(field_array(grid, "weak_line_x")->GetTuple1(0), sp.weak_line_x);
  EXPECT_EQ(field_array(grid, "density")->GetTuple1(0), sp.density);
  vtkDataArray* seed = field_array(grid, "tessellation_seed");
  ASSERT_NE(seed, nullptr);
  EXPECT_EQ(seed->GetVariantValue(0).ToTypeUInt64(), sp.tessellation_seed);
}

TEST(VtkSpecimen, BeamsAndPlatesReadBackExactly) {
  const TempDir tmp;
  const model::Specimen sp = small_specimen();
  write_specimen_vtu(sp, tmp.path());

  auto beams = read_vtu(tmp.path() / "beams.vtu");
  ASSERT_EQ(beams->GetNumberOfCells(), 5);
  ASSERT_EQ(beams->GetNumberOfPoints(), 5);  // the grain centroids
  for (std::size_t g = 0; g < sp.grains.size(); ++g)
    expect_point(beams, static_cast<vtkIdType>(g), sp.grains[g].centroid);
  const char* doubles[] = {"l0", "width", "eps_th", "theta_th", "y_weak"};
  for (const char* name : doubles) {
    vtkDataArray* a = cell_array(beams, name);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->GetDataType(), VTK_DOUBLE) << name;
  }
  EXPECT_EQ(cell_array(beams, "breakable")->GetDataType(), VTK_UNSIGNED_CHAR);
  EXPECT_TRUE(is_int64(cell_array(beams, "id")));
  for (std::size_t b = 0; b < sp.beams.size(); ++b) {
    const vtkIdType c = static_cast<vtkIdType>(b);
    const model::Beam& beam = sp.beams[b];
    EXPECT_EQ(beams->GetCellType(c), VTK_LINE);
    EXPECT_EQ(cell_points(beams, c), (std::vector<vtkIdType>{beam.i, beam.j}));
    EXPECT_EQ(cell_array(beams, "id")->GetTuple1(c), static_cast<double>(b));
    EXPECT_EQ(cell_array(beams, "grain_i")->GetTuple1(c), beam.i);
    EXPECT_EQ(cell_array(beams, "grain_j")->GetTuple1(c), beam.j);
    EXPECT_EQ(cell_array(beams, "l0")->GetTuple1(c), beam.l0);
    EXPECT_EQ(cell_array(beams, "width")->GetTuple1(c), beam.width);
    EXPECT_EQ(cell_array(beams, "eps_th")->GetTuple1(c), beam.eps_th);
    EXPECT_EQ(cell_array(beams, "theta_th")->GetTuple1(c), beam.theta_th);
    EXPECT_EQ(cell_array(beams, "y_weak")->GetTuple1(c), beam.y_weak);
    EXPECT_EQ(cell_array(beams, "breakable")->GetTuple1(c), beam.breakable ? 1.0 : 0.0);
  }

  auto plates = read_vtu(tmp.path() / "plates.vtu");
  ASSERT_EQ(plates->GetNumberOfCells(), 3);
  for (std::size_t p = 0; p < sp.plates.size(); ++p) {
    const vtkIdType c = static_cast<vtkIdType>(p);
    EXPECT_EQ(plates->GetCellType(c), VTK_POLYGON);
    const std::vector<vtkIdType> ids = cell_points(plates, c);
    const std::vector<Vec2> corners = sp.plates[p].corners();
    ASSERT_EQ(ids.size(), corners.size());
    for (std::size_t k = 0; k < ids.size(); ++k) expect_point(plates, ids[k], corners[k]);
    EXPECT_EQ(cell_array(plates, "moving")->GetTuple1(c), sp.plates[p].moving ? 1.0 : 0.0);
    EXPECT_EQ(cell_array(plates, "id")->GetTuple1(c), static_cast<double>(p));
  }
  EXPECT_TRUE(tmp_files(tmp.path()).empty());
}

TEST(VtkSpecimen, EveryLayoutAndCompressorHasUInt64HeadersAndReadsBack) {
  const TempDir tmp;
  const model::Specimen sp = small_specimen();
  const std::pair<VtuCompression, const char*> modes[] = {
      {VtuCompression::zlib, "compressor=\"vtkZLibDataCompressor\""},
      {VtuCompression::lz4, "compressor=\"vtkLZ4DataCompressor\""},
      {VtuCompression::none, nullptr}};
  for (const VtuLayout layout : {VtuLayout::inline_binary, VtuLayout::appended_raw}) {
    for (const auto& [mode, tag] : modes) {
      const fs::path dir =
          tmp.path() / (std::to_string(static_cast<int>(layout)) + "_" + std::to_string(static_cast<int>(mode)));
      write_specimen_vtu(sp, dir, {mode, 0, layout});
      const std::string text = slurp(dir / "grains.vtu");
      EXPECT_NE(text.find("header_type=\"UInt64\""), std::string::npos);
      EXPECT_NE(text.find("type=\"Int64\" Name=\"id\""), std::string::npos);
      if (layout == VtuLayout::appended_raw) {
        EXPECT_NE(text.find("<AppendedData encoding=\"raw\">"), std::string::npos);
      } else {
        // Inline: no appended block, every array's data inside its element, base64 only.
        EXPECT_EQ(text.find("AppendedData"), std::string::npos);
        EXPECT_NE(text.find("format=\"binary\""), std::string::npos);
        EXPECT_EQ(text.find("format=\"appended\""), std::string::npos);
        const auto raw = std::count_if(text.begin(), text.end(), [](char c) {
          const auto ch = static_cast<unsigned char>(c);
          return ch >= 0x7f || (ch < 0x20 && ch != '\n' && ch != '\t');
        });
        EXPECT_EQ(raw, 0) << "inline files are text: XML and base64";
      }
      if (tag != nullptr)
        EXPECT_NE(text.find(tag), std::string::npos) << tag;
      else
        EXPECT_EQ(text.find("compressor="), std::string::npos);
      // Each variant reads back to the same specimen.
      auto grid = read_vtu(dir / "grains.vtu");
      EXPECT_EQ(grid->GetNumberOfCells(), 5);
      EXPECT_EQ(cell_array(grid, "inertia")->GetTuple1(4), sp.grains[4].inertia);
    }
  }
}

TEST(VtkSpecimen, LayoutAndCompressionWordsOfTheSceneKeys) {
  const VtuOptions d = vtu_options("inline", "zlib");
  EXPECT_EQ(d.layout, VtuLayout::inline_binary);
  EXPECT_EQ(d.compression, VtuCompression::zlib);
  EXPECT_EQ(vtu_options("appended", "lz4").layout, VtuLayout::appended_raw);
  EXPECT_EQ(vtu_options("appended", "none").compression, VtuCompression::none);
  EXPECT_THROW((void)vtu_options("ascii", "zlib"), std::invalid_argument);
  EXPECT_THROW((void)vtu_options("inline", "bzip2"), std::invalid_argument);
  // The scene's defaults are the layout every ParaView reads.
  const VtuOptions def{};
  EXPECT_EQ(def.layout, VtuLayout::inline_binary);
}

TEST(VtkSpecimen, EmptySetsAreSkippedNotWritten) {
  const TempDir tmp;
  model::Specimen sp = small_specimen();
  sp.beams.clear();
  sp.breakable.clear();
  sp.plates.clear();
  const VtuReport report = write_specimen_vtu(sp, tmp.path());
  ASSERT_EQ(report.written.size(), 1U);
  EXPECT_EQ(report.written[0], tmp.path() / "grains.vtu");
  EXPECT_EQ(report.skipped, (std::vector<std::string>{"beams", "plates"}));
  EXPECT_FALSE(fs::exists(tmp.path() / "beams.vtu"));
  EXPECT_FALSE(fs::exists(tmp.path() / "plates.vtu"));

  const VtuReport none = write_specimen_vtu(model::Specimen{}, tmp.path() / "empty");
  EXPECT_TRUE(none.written.empty());
  EXPECT_EQ(none.skipped.size(), 3U);
  EXPECT_TRUE(fs::is_empty(tmp.path() / "empty"));
}

TEST(VtkSpecimen, BadSpecimenThrowsAndLeavesNothingBehind) {
  const TempDir tmp;
  model::Specimen sp = small_specimen();
  sp.beams[2].j = 99;
  EXPECT_THROW(write_specimen_vtu(sp, tmp.path()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(tmp.path() / "beams.vtu"));
  EXPECT_TRUE(tmp_files(tmp.path()).empty());

  // A folder that cannot be created: a regular file stands in its way.
  std::ofstream(tmp.path() / "blocker") << "x";
  EXPECT_THROW(write_specimen_vtu(small_specimen(), tmp.path() / "blocker" / "sub"),
               std::filesystem::filesystem_error);
}

}  // namespace
}  // namespace crackle::io::testing
