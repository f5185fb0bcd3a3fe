#include "io/vtk_paraview.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

#include "io/vtk_grid.hpp"
#include "io/output_dir.hpp"
#include "io/vtk_output.hpp"

namespace crackle::io {

namespace {

// The state script; write_paraview_script fills in the @...@ markers. It sticks to
// paraview.simple calls that exist from ParaView 5.6 to 5.13 and catches the differences
// where they exist (Threshold's range properties changed in 5.10, the background palette
// switch arrived in 5.10). Styles follow the rendered frames (render/frame_renderer.cpp):
// white background, light grey grains, slate plates, near-black cracks, magenta tip.
constexpr std::string_view script_template =
    R"PY(# ParaView state for a crackle run, written by crackle::io::write_paraview_script.
# Open it with one of
#   paraview --script=open_in_paraview.py
#   File > Load State... > open_in_paraview.py            (a Python state file)
#   View > Python Shell > Run Script > open_in_paraview.py
#   pvpython open_in_paraview.py                          (prints what it loaded)
# Layers (docs/paraview.md), back to front: grains, plates, intact beams coloured by the
# axial strain eps, cracks (the shared edges of broken beams), the crack tip.
# Play the animation to step through the frames.
import os

from paraview.simple import *  # noqa: F401,F403


def _run_folder():
    """This file's folder; else the working directory; else where the script was written."""
    candidates = []
    try:
        candidates.append(os.path.dirname(os.path.abspath(__file__)))
    except NameError:  # run without __file__
        pass
    written = @HERE@
    # A run is written into "<run>.partial" and renamed when complete (io::OutputDir).
    candidates += [os.getcwd(), written]
    if written.endswith(".partial"):
        candidates.append(written[: -len(".partial")])
    for folder in candidates:
        if os.path.isdir(os.path.join(folder, "vtu")):
            return folder
    return candidates[0]


HERE = _run_folder()

# One ParaView collection per set. A set without a file yet (cracks before the first
# break) is left out.
FILES = [
    ("grains", "grains.pvd"),
    ("plates", "plates.pvd"),
    ("beams", "beams.pvd"),
    ("cracks", "cracks.pvd"),
    ("tip", "tip.pvd"),
]

# Symmetric colour range of the beams' eps: [-EPS_RANGE, EPS_RANGE]. None = the largest
# per-frame automatic range of the rendered frames (field data eps_range) over a sample.
EPS_RANGE = @EPS_RANGE@

# The beams' colour code of Timar & Kun (PRE 2011, Fig. 2): "yellow: nearly unstressed
# beams; red and black: elongated beams; blue and green: compressed beams", as the stops
# (eps / EPS_RANGE, r, g, b) of the rendered frames (render::strain_colour_stops).
EPS_COLOURS = @EPS_COLOURS@

BACKGROUND_RGB = [1.0, 1.0, 1.0]
GRAIN_RGB = [0.86, 0.86, 0.86]
GRAIN_EDGE_RGB = [0.52, 0.52, 0.52]
PLATE_RGB = [0.32, 0.36, 0.44]
CRACK_RGB = [0.08, 0.08, 0.08]
TIP_RGB = [0.85, 0.0, 0.85]


def _timesteps(source):
    times = source.TimestepValues
    if times is None:
        return []
    try:
        return list(times)
    except TypeError:  # a single time comes back as a number
        return [times]


def _sample(times, count):
    if len(times) <= count:
        return times
    step = (len(times) - 1) / float(count - 1)
    return [times[int(round(k * step))] for k in range(count)]


def _field_value(source, name):
    try:
        info = source.FieldData[name]
    except (KeyError, AttributeError, TypeError, IndexError):
        return None
    return None if info is None else info.GetRange()[0]


def _auto_eps_range(beams, samples=12):
    """Largest per-frame eps_range (else max |eps|) over up to `samples` frames."""
    peak = 0.0
    for t in _sample(_timesteps(beams) or [0.0], samples):
        beams.UpdatePipeline(t)
        r = _field_value(beams, "eps_range")
        if r is None:
            lo, hi = beams.CellData["eps"].GetRange()
            r = max(abs(lo), abs(hi))
        peak = max(peak, r)
    return peak if peak > 0.0 else 1e-9


def _keep_intact(beams):
    """Beams with broken == 0, as in the rendered frames (a broken beam has eps = 0)."""
    intact = Threshold(Input=beams)
    intact.Scalars = ["CELLS", "broken"]
    try:  # ParaView >= 5.10
        intact.LowerThreshold = 0
        intact.UpperThreshold = 0
    except AttributeError:
        intact.ThresholdRange = [0, 0]
    return intact


def _solid(display, rgb):
    try:
        ColorBy(display, None)
    except RuntimeError:  # ParaView 5.11: "invalid association string 'NONE'" when nothing is coloured yet
        display.ColorArrayName = ["POINTS", ""]
    display.DiffuseColor = rgb
    display.AmbientColor = rgb


def _layer(display, z):
    """Draw in front of earlier layers: all data lie in z = 0 and the camera looks down -z."""
    display.Position = [0.0, 0.0, z]


view = GetActiveViewOrCreate("RenderView")
try:  # ParaView >= 5.10 takes the background from the palette unless told otherwise
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
view.Background = BACKGROUND_RGB

sources = {}
for name, file in FILES:
    path = os.path.join(HERE, file)
    if os.path.exists(path):
        reader = PVDReader(FileName=path)
        RenameSource(file, reader)
        sources[name] = reader

if "grains" in sources:
    d = Show(sources["grains"], view)
    d.SetRepresentationType("Surface With Edges")
    _solid(d, GRAIN_RGB)
    d.EdgeColor = GRAIN_EDGE_RGB

if "plates" in sources:
    d = Show(sources["plates"], view)
    _solid(d, PLATE_RGB)
    _layer(d, 0.1)

if "beams" in sources:
    eps_range = EPS_RANGE if EPS_RANGE else _auto_eps_range(sources["beams"])
    intact = _keep_intact(sources["beams"])
    RenameSource("intact beams", intact)
    d = Show(intact, view)
    ColorBy(d, ("CELLS", "eps"))
    d.LineWidth = 2.0
    _layer(d, 0.2)
    lut = GetColorTransferFunction("eps")
    try:  # ParaView >= 5.5: keep the range when the time changes
        lut.AutomaticRescaleRangeMode = "Never"
    except AttributeError:
        pass
    lut.ColorSpace = "RGB"
    points = []
    for s, r, g, b in EPS_COLOURS:
        points += [s * eps_range, r, g, b]
    lut.RGBPoints = points
    GetOpacityTransferFunction("eps").RescaleTransferFunction(-eps_range, eps_range)
    d.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = "eps"
    bar.ComponentTitle = ""
    print("beams: eps coloured on [%g, %g]" % (-eps_range, eps_range))

if "cracks" in sources:
    d = Show(sources["cracks"], view)
    _solid(d, CRACK_RGB)
    d.LineWidth = 3.0
    _layer(d, 0.3)

if "tip" in sources:
    d = Show(sources["tip"], view)
    d.SetRepresentationType("Points")
    _solid(d, TIP_RGB)
    d.PointSize = 12.0
    d.RenderPointsAsSpheres = 1
    _layer(d, 0.5)

view.InteractionMode = "2D"
view.OrientationAxesVisibility = 0
GetAnimationScene().UpdateAnimationUsingDataTimeSteps()
ResetCamera(view)
Render(view)
print("opened %s from %s" % (", ".join(sorted(sources)), HERE))

# Batch use (pvbatch, no window): CRACKLE_SCREENSHOT=shot.png saves the view at the last time
# step, or at CRACKLE_TIME, CRACKLE_SCREENSHOT_SIZE pixels (default 1600x800);
# CRACKLE_SCREENSHOT_LEGEND=0 leaves out the colour legend.
SHOT = os.environ.get("CRACKLE_SCREENSHOT")
if SHOT:
    if os.environ.get("CRACKLE_SCREENSHOT_LEGEND", "1") == "0":
        GetScalarBar(GetColorTransferFunction("eps"), view).Visibility = 0
    shot_times = _timesteps(sources["grains"]) if "grains" in sources else []
    shot_t = float(os.environ.get("CRACKLE_TIME", shot_times[-1] if shot_times else 0.0))
    GetAnimationScene().AnimationTime = shot_t
    view.ViewTime = shot_t
    ResetCamera(view)
    size = [int(v) for v in os.environ.get("CRACKLE_SCREENSHOT_SIZE", "1600x800").split("x")]
    SaveScreenshot(SHOT, view, ImageResolution=size)
    print("saved %s at t = %.17g" % (SHOT, shot_t))
)PY";

void replace(std::string& s, std::string_view marker, const std::string& value) {
  const std::size_t at = s.find(marker);
  if (at != std::string::npos) s.replace(at, marker.size(), value);
}

/// The stops as a Python list of (s, r, g, b) tuples, one per line.
std::string python_stops(const std::vector<EpsColour>& stops) {
  if (stops.size() < 2)
    throw std::invalid_argument("write_paraview_script: need >= 2 colour stops");
  std::string out = "[\n";
  for (std::size_t k = 0; k < stops.size(); ++k) {
    if (k > 0 && !(stops[k].s > stops[k - 1].s))
      throw std::invalid_argument("write_paraview_script: colour stops must ascend in s");
    const EpsColour& c = stops[k];
    out += fmt::format("    ({}, {}, {}, {}),\n", c.s, c.rgb[0], c.rgb[1], c.rgb[2]);
  }
  return out + "]";
}

}  // namespace

std::vector<EpsColour> paper_eps_colours() {
  return {
      {-1.0, {0.05, 0.15, 0.85}},  // blue: strongly compressed
      {-0.5, {0.10, 0.65, 0.20}},  // green: compressed
      {0.0, {1.00, 0.88, 0.10}},   // yellow: unstressed
      {0.5, {0.90, 0.06, 0.04}},   // red: stretched
      {1.0, {0.00, 0.00, 0.00}},   // black: strongly stretched
  };
}

std::filesystem::path write_paraview_script(const std::filesystem::path& dir,
                                            const ParaviewScriptOptions& options) {
  std::string text(script_template);
  replace(text, "@EPS_COLOURS@", python_stops(options.eps_colours));
  // A JSON string literal (ASCII-escaped) is also a valid Python string literal.
  replace(text, "@HERE@",
          nlohmann::json(std::filesystem::absolute(dir).string())
              .dump(-1, ' ', true, nlohmann::json::error_handler_t::replace));
  replace(text, "@EPS_RANGE@",
          options.eps_range > 0.0 ? fmt::format("{}", options.eps_range) : std::string("None"));
  std::filesystem::create_directories(dir);
  std::filesystem::path path = dir / "open_in_paraview.py";
  io::write_text_atomic(path, text);
  return path;
}

}  // namespace crackle::io
