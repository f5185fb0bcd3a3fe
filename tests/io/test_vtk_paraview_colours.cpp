// The ParaView script and the VTU frames use the rendered frames' colour code and automatic
// range: io's copies against render's originals (render::strain_colour_stops, strain_range).
#include <random>

#include "io/vtk_fixture.hpp"
#include "io/vtk_paraview.hpp"
#include "io/vtk_series.hpp"
#include "render/strain_colour.hpp"

namespace crackle::io::testing {
namespace {

TEST(VtkParaviewColours, StopsMatchTheRenderer) {
  const std::vector<EpsColour> io_stops = paper_eps_colours();
  const auto render_stops = render::strain_colour_stops();
  ASSERT_EQ(io_stops.size(), render_stops.size());
  for (std::size_t k = 0; k < io_stops.size(); ++k) {
    EXPECT_NEAR(io_stops[k].s, static_cast<double>(render_stops[k].s), 1e-7) << k;
    for (std::size_t c = 0; c < 3; ++c)
      EXPECT_NEAR(io_stops[k].rgb[c], static_cast<double>(render_stops[k].rgb[c]), 1e-7) << k;
  }
}

TEST(VtkParaviewColours, FrameEpsRangeIsTheRenderersAutomaticRange) {
  const TempDir tmp;
  const model::Specimen sp = chain_specimen(200);
  model::Snapshot s = chain_snapshot(sp);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.01F, 0.01F);
  for (float& e : s.eps) e = u(rng);
  for (std::size_t b = 0; b < s.broken.size(); b += 7) s.broken[b] = 1;  // excluded
  for (std::size_t b = 0; b < s.broken.size(); b += 7) s.eps[b] = 1.0F;  // would dominate
  VtuSeries series(tmp.path(), sp);
  series.write(s);
  auto beams = read_vtu(tmp.path() / "vtu" / "beams_000000.vtu");
  EXPECT_EQ(field_array(beams, "eps_range")->GetTuple1(0),
            render::strain_range(s.eps, s.broken, 0.0));
}

}  // namespace
}  // namespace crackle::io::testing
