#include "render/frame_renderer.hpp"

#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkChartXY.h>
#include <vtkColorTransferFunction.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkCoordinate.h>
#include <vtkDataObject.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOpenGLPolyDataMapper.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkShaderProperty.h>
#include <vtkSmartPointer.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUniforms.h>
#include <vtkUnsignedCharArray.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "render/egl_context.hpp"
#include "render/egl_render_window.hpp"
#include "render/render_error.hpp"
#include "render/shaders.hpp"
#include "render/strain_colour.hpp"

namespace crackle::render {

using model::Vec2;

View parse_view(std::string_view name) {
  if (name == "bar") return View::bar;
  if (name == "tip") return View::tip;
  if (name == "both") return View::both;
  throw std::invalid_argument("render view must be \"bar\", \"tip\" or \"both\", not \"" +
                              std::string(name) + "\"");
}

std::string_view view_name(View v) {
  switch (v) {
    case View::bar: return "bar";
    case View::tip: return "tip";
    case View::both: return "both";
  }
  return "?";
}

RenderOptions RenderOptions::from(const scene::RenderDef& def) {
  RenderOptions o;
  o.width = static_cast<int>(def.width);
  o.height = static_cast<int>(def.height);
  o.view = parse_view(def.view);
  o.strain_range = def.strain_range;
  o.tip_window = def.tip_window;
  o.draw_cracks = def.draw_cracks;
  return o;
}

namespace {

// Depth layers (the camera looks down -z from z = 10): later layers cover earlier ones.
constexpr double kZGrains = 0.0, kZPlates = 0.1, kZBeams = 0.2, kZCracks = 0.3, kZFpz = 0.35,
                 kZDotsBg = 0.38, kZDots = 0.4, kZFrame = 0.45, kZTipBg = 0.48, kZTip = 0.5,
                 kZScaleBg = 0.6, kZScale = 0.7;

constexpr std::array<double, 3> kGrainFill{0.86, 0.86, 0.86};
constexpr std::array<double, 3> kGrainEdge{0.52, 0.52, 0.52};
constexpr std::array<double, 3> kPlateFill{0.32, 0.36, 0.44};
constexpr std::array<double, 3> kCrack{0.08, 0.08, 0.08};
constexpr std::array<double, 3> kBrokenDot{0.92, 0.0, 0.0};
constexpr std::array<double, 3> kTipMarker{0.85, 0.0, 0.85};  // magenta: crack tip + process zone
constexpr std::array<double, 3> kBlack{0.0, 0.0, 0.0};
constexpr std::array<double, 3> kWhite{1.0, 1.0, 1.0};

std::string default_font() {
  for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
    if (std::filesystem::exists(f)) return f;
  return "";
}

void style_text(vtkTextProperty* p, const std::string& font, int size,
                const std::array<double, 3>& rgb = kBlack) {
  if (!font.empty()) {
    p->SetFontFamily(VTK_FONT_FILE);
    p->SetFontFile(font.c_str());
  } else {
    p->SetFontFamilyToArial();
  }
  p->SetFontSize(size);
  p->SetColor(rgb[0], rgb[1], rgb[2]);
  p->BoldOff();
  p->ItalicOff();
  p->ShadowOff();
}

/// Largest 1, 2 or 5 × 10^k not above x.
double nice_floor(double x) {
  if (!(x > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= x) return m * p;
  return p;
}

/// Smallest 1, 2, 2.5, 5 × 10^k not below x.
double nice_ceil(double x) {
  if (!(x > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= x * (1.0 - 1e-12)) return m * p;
  return 10.0 * p;
}

/// x rounded up to two significant digits (0.0196 -> 0.020, 0.0213 -> 0.022).
double round_up_2(double x) {
  if (!(x > 0.0)) return x;
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  return std::ceil(x / unit * (1.0 - 1e-6)) * unit;
}

std::string format_length(double v) { return fmt::format("{:g} l\u209a", v); }

/// A polygon soup rebuilt every frame: points (x, y, z), polygon cells, optional per-point
/// float attribute "crackle_eps".
class Mesh {
 public:
  explicit Mesh(bool with_eps = false) {
    coords_->SetNumberOfComponents(3);
    points_->SetData(coords_);
    poly_->SetPoints(points_);
    poly_->SetPolys(cells_);
    if (with_eps) {
      eps_ = vtkSmartPointer<vtkFloatArray>::New();
      eps_->SetName("crackle_eps");
      eps_->SetNumberOfComponents(1);
      poly_->GetPointData()->AddArray(eps_);
    }
    clear();
  }
  void clear() {
    xyz_.clear();
    val_.clear();
    off_.assign(1, 0);
    conn_.clear();
  }
  [[nodiscard]] bool empty() const { return conn_.empty(); }

  void polygon(const std::vector<Vec2>& v, double z, float e = 0.0F) {
    for (const Vec2& p : v) point(p, z, e);
    off_.push_back(static_cast<vtkIdType>(conn_.size()));
  }
  /// A rectangle of half-width hw along a→b.
  void segment(const Vec2& a, const Vec2& b, double hw, double z, float e = 0.0F) {
    Vec2 d = b - a;
    const double len = d.norm();
    if (!(len > 0.0)) return;
    d /= len;
    const Vec2 n(-d.y() * hw, d.x() * hw);
    polygon({a - n, b - n, b + n, a + n}, z, e);
  }
  void disc(const Vec2& c, double r, double z, int sides = 20) {
    std::vector<Vec2> v;
    v.reserve(static_cast<std::size_t>(sides));
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * M_PI * k / sides;
      v.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
    }
    polygon(v, z);
  }
  /// Outline rectangle [lo, hi] drawn with line half-width hw.
  void frame(const Vec2& lo, const Vec2& hi, double hw, double z) {
    segment({lo.x() - hw, lo.y()}, {hi.x() + hw, lo.y()}, hw, z);
    segment({lo.x() - hw, hi.y()}, {hi.x() + hw, hi.y()}, hw, z);
    segment({lo.x(), lo.y()}, {lo.x(), hi.y()}, hw, z);
    segment({hi.x(), lo.y()}, {hi.x(), hi.y()}, hw, z);
  }

  void commit() {
    const auto n = static_cast<vtkIdType>(xyz_.size() / 3);
    coords_->SetNumberOfTuples(n);
    if (n > 0) std::memcpy(coords_->GetPointer(0), xyz_.data(), xyz_.size() * sizeof(float));
    coords_->Modified();
    points_->Modified();
    offsets_->SetNumberOfValues(static_cast<vtkIdType>(off_.size()));
    std::memcpy(offsets_->GetPointer(0), off_.data(), off_.size() * sizeof(vtkIdType));
    connectivity_->SetNumberOfValues(static_cast<vtkIdType>(conn_.size()));
    if (!conn_.empty())
      std::memcpy(connectivity_->GetPointer(0), conn_.data(), conn_.size() * sizeof(vtkIdType));
    cells_->SetData(offsets_, connectivity_);
    cells_->Modified();
    if (eps_) {
      eps_->SetNumberOfTuples(n);
      if (n > 0) std::memcpy(eps_->GetPointer(0), val_.data(), val_.size() * sizeof(float));
      eps_->Modified();
    }
    poly_->Modified();
  }
  [[nodiscard]] vtkPolyData* data() { return poly_; }

 private:
  void point(const Vec2& p, double z, float e) {
    conn_.push_back(static_cast<vtkIdType>(xyz_.size() / 3));
    xyz_.push_back(static_cast<float>(p.x()));
    xyz_.push_back(static_cast<float>(p.y()));
    xyz_.push_back(static_cast<float>(z));
    if (eps_) val_.push_back(e);
  }

  vtkNew<vtkPolyData> poly_;
  vtkNew<vtkPoints> points_;
  vtkNew<vtkFloatArray> coords_;
  vtkNew<vtkCellArray> cells_;
  vtkNew<vtkIdTypeArray> offsets_, connectivity_;
  vtkSmartPointer<vtkFloatArray> eps_;
  std::vector<float> xyz_, val_;
  std::vector<vtkIdType> off_, conn_;
};

vtkSmartPointer<vtkActor> flat_actor(vtkPolyData* data, const std::array<double, 3>& rgb) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  vtkProperty* p = actor->GetProperty();
  p->LightingOff();
  p->SetAmbient(0.0);
  p->SetDiffuse(1.0);
  p->SetSpecular(0.0);
  p->SetColor(rgb[0], rgb[1], rgb[2]);
  return actor;
}

/// Pixel rectangle of a pane; y0 counted from the bottom row (GL convention).
struct Rect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
};

void set_viewport(vtkRenderer* ren, const Rect& r, int W, int H) {
  ren->SetViewport(static_cast<double>(r.x0) / W, static_cast<double>(r.y0) / H,
                   static_cast<double>(r.x0 + r.w) / W, static_cast<double>(r.y0 + r.h) / H);
}

/// One world view (the whole bar or the tip close-up) in its own renderer.
struct Pane {
  View kind = View::bar;
  Rect rect;
  vtkNew<vtkRenderer> ren;
  double cx = 0.0, cy = 0.0, scale = 1.0;  // camera centre and half height [l_p]

  Mesh grains, plates, beams{true}, cracks, dots_bg, dots, fpz, frame, tip_bg, tip, scale_bg, scale_bar;
  vtkSmartPointer<vtkActor> grains_actor, plates_actor, beams_actor, cracks_actor, dots_bg_actor,
      dots_actor, fpz_actor, frame_actor, tip_bg_actor, tip_actor, scale_bg_actor, scale_actor;
  vtkNew<vtkTextActor> scale_label, title;

  [[nodiscard]] double aspect() const { return static_cast<double>(rect.w) / rect.h; }
  [[nodiscard]] double wpp() const { return 2.0 * scale / rect.h; }  // world units per pixel
  [[nodiscard]] double half_width() const { return scale * aspect(); }
};

struct ChartPane {
  Rect rect;
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkContextActor> actor;
  vtkNew<vtkChartXY> chart;
};

void style_axis(vtkAxis* axis, const std::string& title, const std::string& font, int size) {
  axis->SetTitle(title);
  style_text(axis->GetTitleProperties(), font, size);
  style_text(axis->GetLabelProperties(), font, std::max(8, size - 2));
  axis->SetBehavior(vtkAxis::FIXED);
  axis->GetGridPen()->SetColor(225, 225, 225, 255);
}

/// shaders/strain_colour.glsl with the colour stops written in as GLSL constants.
std::string strain_colour_glsl() {
  std::string text = shader_source("strain_colour.glsl");
  const std::string marker = "//CRACKLE::StrainStops";
  const auto at = text.find(marker);
  if (at == std::string::npos) throw RenderError("strain_colour.glsl lacks the " + marker + " line");
  const auto stops = strain_colour_stops();
  std::string pos, col;
  for (std::size_t k = 0; k < stops.size(); ++k) {
    const auto& st = stops[k];
    pos += fmt::format("{}{:.9g}", k ? ", " : "", static_cast<double>(st.s));
    col += fmt::format("{}vec3({:.9g}, {:.9g}, {:.9g})", k ? ", " : "", static_cast<double>(st.rgb[0]),
                       static_cast<double>(st.rgb[1]), static_cast<double>(st.rgb[2]));
  }
  const std::string defs = fmt::format(
      "const int crackleStopCount = {0};\n"
      "const float crackleStopPos[{0}] = float[{0}]({1});\n"
      "const vec3 crackleStopColour[{0}] = vec3[{0}]({2});\n",
      stops.size(), pos, col);
  text.replace(at, marker.size(), defs);
  return text;
}

vtkFloatArray* column(vtkTable* t, const char* name) {
  vtkNew<vtkFloatArray> a;
  a->SetName(name);
  a->SetNumberOfTuples(1);
  a->SetValue(0, 0.0F);
  t->AddColumn(a);
  return a;
}

}  // namespace

struct FrameRenderer::Impl {
  const model::Specimen& spec;
  RenderOptions opt;
  std::string font;
  int font_px = 14;

  EglContext context;
  vtkSmartPointer<EglRenderWindow> window;
  vtkNew<vtkRenderer> background;

  std::vector<double> cross_s;  // per breakable rank: chord parameter of the weak-line crossing
  std::array<double, 4> bar_box{};  // xmin, xmax, ymin, ymax of the bar view [l_p]

  std::vector<std::unique_ptr<Pane>> panes;
  ChartPane force_chart, damage_chart;
  vtkNew<vtkTable> force_table, point_table, raw_table, avg_table, tip_table;
  vtkFloatArray *force_t = nullptr, *force_f = nullptr, *point_t = nullptr, *point_f = nullptr;
  vtkFloatArray *raw_y = nullptr, *raw_d = nullptr, *avg_y = nullptr, *avg_d = nullptr;
  vtkFloatArray *tip_y = nullptr, *tip_d = nullptr;

  Rect info_rect;
  vtkNew<vtkRenderer> info;
  vtkNew<vtkTextActor> info_text;
  vtkNew<vtkScalarBarActor> colour_bar;
  vtkNew<vtkColorTransferFunction> ctf;
  vtkNew<vtkUnsignedCharArray> pixels;

  Impl(const RenderOptions& o, const model::Specimen& s) : spec(s), opt(o) {
    font = opt.font_file.empty() ? default_font() : opt.font_file;
    font_px = std::clamp(opt.height / 48, 9, 40);

    window = vtkSmartPointer<EglRenderWindow>::New();
    window->SetSize(opt.width, opt.height);
    window->AttachContext(&context);
    window->SetNumberOfLayers(1);
    background->SetBackground(1.0, 1.0, 1.0);
    background->SetViewport(0.0, 0.0, 1.0, 1.0);
    window->AddRenderer(background);

    init_geometry();
    layout();
    for (auto& p : panes) init_pane(*p);
    init_charts();
    init_info();
  }

  ~Impl() {
    try {
      context.make_current();
      window->Finalize();
    } catch (...) {
    }
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // ---------------------------------------------------------------- setup

  void init_geometry() {
    double xmin = std::numeric_limits<double>::max(), xmax = -xmin, ymin = xmin, ymax = -xmin;
    auto grow = [&](const Vec2& p) {
      xmin = std::min(xmin, p.x());
      xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    };
    for (std::size_t g = 0; g < spec.grains.size(); ++g)
      for (const Vec2& v : spec.local_vertices(g)) grow(spec.grains[g].centroid + v);
    for (const auto& p : spec.plates) {
      grow(p.centre - Vec2(p.side / 2, p.side / 2));
      grow(p.centre + Vec2(p.side / 2, p.side / 2));
    }
    if (!(xmax > xmin)) {
      xmin = 0.0;
      xmax = std::max(1.0, spec.length);
      ymin = 0.0;
      ymax = std::max(1.0, spec.height);
    }
    const double m = 0.03 * std::max(xmax - xmin, ymax - ymin);
    bar_box = {xmin - m, xmax + m, ymin - m, ymax + m};

    cross_s.clear();
    for (std::uint32_t b : spec.breakable) {
      const auto& beam = spec.beams[b];
      const Vec2& ci = spec.grains[beam.i].centroid;
      const Vec2& cj = spec.grains[beam.j].centroid;
      const double dx = cj.x() - ci.x();
      cross_s.push_back(std::fabs(dx) > 1e-12 ? std::clamp((spec.weak_line_x - ci.x()) / dx, 0.0, 1.0)
                                              : 0.5);
    }
  }

  void layout() {
    const int W = opt.width, H = opt.height;
    auto px = [](double f, int n) { return static_cast<int>(std::lround(f * n)); };
    Rect bar, tip, fch, dch;
    bool has_bar = false, has_tip = false;
    switch (opt.view) {
      case View::bar: {
        const int top = px(0.68, H);
        bar = {0, H - top, W, top};
        has_bar = true;
        const int hb = H - top;
        fch = {0, 0, px(0.42, W), hb};
        dch = {px(0.42, W), 0, px(0.84, W) - px(0.42, W), hb};
        info_rect = {px(0.84, W), 0, W - px(0.84, W), hb};
        break;
      }
      case View::tip: {
        const int wt = px(0.6, W);
        tip = {0, 0, wt, H};
        has_tip = true;
        fch = {wt, px(0.6, H), W - wt, H - px(0.6, H)};
        dch = {wt, px(0.27, H), W - wt, px(0.6, H) - px(0.27, H)};
        info_rect = {wt, 0, W - wt, px(0.27, H)};
        break;
      }
      case View::both: {
        const int top = px(0.58, H), wb = px(0.66, W);
        bar = {0, H - top, wb, top};
        tip = {wb, H - top, W - wb, top};
        has_bar = has_tip = true;
        const int hb = H - top;
        fch = {0, 0, px(0.4, W), hb};
        dch = {px(0.4, W), 0, px(0.8, W) - px(0.4, W), hb};
        info_rect = {px(0.8, W), 0, W - px(0.8, W), hb};
        break;
      }
    }
    if (has_bar) {
      auto p = std::make_unique<Pane>();
      p->kind = View::bar;
      p->rect = bar;
      panes.push_back(std::move(p));
    }
    if (has_tip) {
      auto p = std::make_unique<Pane>();
      p->kind = View::tip;
      p->rect = tip;
      panes.push_back(std::move(p));
    }
    force_chart.rect = fch;
    damage_chart.rect = dch;
  }

  void init_pane(Pane& p) {
    p.ren->SetBackground(1.0, 1.0, 1.0);
    set_viewport(p.ren, p.rect, opt.width, opt.height);
    vtkCamera* cam = p.ren->GetActiveCamera();
    cam->ParallelProjectionOn();
    window->AddRenderer(p.ren);

    p.grains_actor = flat_actor(p.grains.data(), kGrainFill);
    p.grains_actor->GetProperty()->EdgeVisibilityOn();
    p.grains_actor->GetProperty()->SetEdgeColor(kGrainEdge[0], kGrainEdge[1], kGrainEdge[2]);
    p.grains_actor->GetProperty()->SetLineWidth(1.0F);
    p.plates_actor = flat_actor(p.plates.data(), kPlateFill);
    p.plates_actor->GetProperty()->EdgeVisibilityOn();
    p.plates_actor->GetProperty()->SetEdgeColor(0.0, 0.0, 0.0);

    p.beams_actor = flat_actor(p.beams.data(), kWhite);
    init_strain_shader(p.beams_actor);

    p.cracks_actor = flat_actor(p.cracks.data(), kCrack);
    p.dots_bg_actor = flat_actor(p.dots_bg.data(), kBlack);
    p.dots_actor = flat_actor(p.dots.data(), kBrokenDot);
    p.fpz_actor = flat_actor(p.fpz.data(), kTipMarker);
    p.frame_actor = flat_actor(p.frame.data(), kTipMarker);
    p.tip_bg_actor = flat_actor(p.tip_bg.data(), kBlack);
    p.tip_actor = flat_actor(p.tip.data(), kTipMarker);
    p.scale_bg_actor = flat_actor(p.scale_bg.data(), kWhite);
    p.scale_actor = flat_actor(p.scale_bar.data(), kBlack);
    for (auto* a : {p.grains_actor.Get(), p.plates_actor.Get(), p.beams_actor.Get(),
                    p.cracks_actor.Get(), p.dots_bg_actor.Get(), p.dots_actor.Get(),
                    p.fpz_actor.Get(), p.frame_actor.Get(), p.tip_bg_actor.Get(), p.tip_actor.Get(),
                    p.scale_bg_actor.Get(), p.scale_actor.Get()})
      p.ren->AddActor(a);

    style_text(p.scale_label->GetTextProperty(), font, font_px);
    p.scale_label->GetTextProperty()->SetVerticalJustificationToCentered();
    p.scale_label->GetTextProperty()->SetJustificationToLeft();
    p.scale_label->GetPositionCoordinate()->SetCoordinateSystemToViewport();
    p.ren->AddActor2D(p.scale_label);

    if (p.kind == View::tip) {
      style_text(p.title->GetTextProperty(), font, font_px);
      p.title->GetTextProperty()->SetJustificationToLeft();
      p.title->GetTextProperty()->SetVerticalJustificationToTop();
      p.title->GetTextProperty()->SetBackgroundColor(1.0, 1.0, 1.0);
      p.title->GetTextProperty()->SetBackgroundOpacity(0.85);
      p.title->GetPositionCoordinate()->SetCoordinateSystemToViewport();
      p.title->SetPosition(6.0, p.rect.h - 6.0);
      p.title->SetInput(fmt::format("crack tip, {:g} \u00d7 {:g} l\u209a", opt.tip_window,
                                    opt.tip_window).c_str());
      p.ren->AddActor2D(p.title);
    }
  }

  void init_strain_shader(vtkActor* actor) {
    auto* mapper = vtkOpenGLPolyDataMapper::SafeDownCast(actor->GetMapper());
    if (mapper == nullptr)
      throw RenderError("the VTK object factory gave no vtkOpenGLPolyDataMapper (is the "
                        "RenderingOpenGL2 module initialised?)");
    mapper->MapDataArrayToVertexAttribute("crackleEps", "crackle_eps",
                                          vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
    vtkShaderProperty* sp = actor->GetShaderProperty();
    sp->AddVertexShaderReplacement("//VTK::Color::Dec", true,
                                   "//VTK::Color::Dec\n" + shader_source("beam_vs_dec.glsl"), false);
    sp->AddVertexShaderReplacement("//VTK::Color::Impl", true,
                                   "//VTK::Color::Impl\n" + shader_source("beam_vs_impl.glsl"), false);
    sp->AddFragmentShaderReplacement("//VTK::Color::Dec", true,
                                     "//VTK::Color::Dec\n" + shader_source("beam_fs_dec.glsl") +
                                         strain_colour_glsl(),
                                     false);
    sp->AddFragmentShaderReplacement("//VTK::Light::Impl", true,
                                     "//VTK::Light::Impl\n" + shader_source("beam_fs_impl.glsl"), false);
    vtkUniforms* u = sp->GetFragmentCustomUniforms();
    u->SetUniformf("crackleStrainRange", 1.0F);
  }

  void init_charts() {
    const int fs = std::max(8, font_px - 2);
    for (ChartPane* c : {&force_chart, &damage_chart}) {
      c->ren->SetBackground(1.0, 1.0, 1.0);
      set_viewport(c->ren, c->rect, opt.width, opt.height);
      window->AddRenderer(c->ren);
      c->actor->GetScene()->AddItem(c->chart);
      c->actor->GetScene()->SetRenderer(c->ren);
      c->ren->AddActor(c->actor);
      c->chart->SetShowLegend(false);
      style_text(c->chart->GetTitleProperties(), font, font_px);
    }
    // F(t) and the current point
    force_chart.chart->SetTitle("force on the top plate F(t)");
    force_t = column(force_table, "t");
    force_f = column(force_table, "F");
    point_t = column(point_table, "t");
    point_f = column(point_table, "F");
    style_axis(force_chart.chart->GetAxis(vtkAxis::BOTTOM), "t [\u03c4]", font, fs);
    style_axis(force_chart.chart->GetAxis(vtkAxis::LEFT), "F", font, fs);
    vtkPlot* line = force_chart.chart->AddPlot(vtkChart::LINE);
    line->SetInputData(force_table, 0, 1);
    line->SetColor(20, 20, 20, 255);
    line->SetWidth(1.5F);
    auto* now = vtkPlotPoints::SafeDownCast(force_chart.chart->AddPlot(vtkChart::POINTS));
    now->SetInputData(point_table, 0, 1);
    now->SetColor(230, 0, 0, 255);
    now->SetMarkerStyle(vtkPlotPoints::CIRCLE);
    now->SetMarkerSize(static_cast<float>(std::max(6, font_px / 2 + 3)));

    // damage along the weak line
    damage_chart.chart->SetTitle("damage along the weak line");
    raw_y = column(raw_table, "y");
    raw_d = column(raw_table, "d");
    avg_y = column(avg_table, "y");
    avg_d = column(avg_table, "d_avg");
    tip_y = column(tip_table, "y");
    tip_d = column(tip_table, "d");
    style_axis(damage_chart.chart->GetAxis(vtkAxis::BOTTOM), "height y [l\u209a]", font, fs);
    style_axis(damage_chart.chart->GetAxis(vtkAxis::LEFT), "d (broken = 1)", font, fs);
    damage_chart.chart->GetAxis(vtkAxis::BOTTOM)->SetRange(0.0, std::max(1e-9, spec.height));
    damage_chart.chart->GetAxis(vtkAxis::LEFT)->SetRange(-0.05, 1.1);
    auto* raw = vtkPlotPoints::SafeDownCast(damage_chart.chart->AddPlot(vtkChart::POINTS));
    raw->SetInputData(raw_table, 0, 1);
    raw->SetColor(120, 120, 120, 255);
    raw->SetMarkerStyle(vtkPlotPoints::CROSS);
    raw->SetMarkerSize(static_cast<float>(std::max(4, font_px / 3)));
    vtkPlot* avg = damage_chart.chart->AddPlot(vtkChart::LINE);
    avg->SetInputData(avg_table, 0, 1);
    avg->SetColor(200, 0, 0, 255);
    avg->SetWidth(2.0F);
    vtkPlot* tipl = damage_chart.chart->AddPlot(vtkChart::LINE);
    tipl->SetInputData(tip_table, 0, 1);
    tipl->SetColor(217, 0, 217, 255);
    tipl->SetWidth(1.5F);
  }

  void init_info() {
    info->SetBackground(1.0, 1.0, 1.0);
    set_viewport(info, info_rect, opt.width, opt.height);
    window->AddRenderer(info);
    style_text(info_text->GetTextProperty(), font, font_px);
    info_text->GetTextProperty()->SetJustificationToLeft();
    info_text->GetTextProperty()->SetVerticalJustificationToTop();
    info_text->GetTextProperty()->SetLineSpacing(1.15);
    info_text->GetPositionCoordinate()->SetCoordinateSystemToViewport();
    info_text->SetPosition(8.0, info_rect.h - 6.0);
    info->AddActor2D(info_text);

    ctf->SetColorSpaceToRGB();
    colour_bar->SetLookupTable(ctf);
    colour_bar->SetTitle("beam strain \u03b5");
    colour_bar->SetNumberOfLabels(5);
    colour_bar->SetLabelFormat("%+.2g");
    colour_bar->SetMaximumNumberOfColors(256);
    colour_bar->UnconstrainedFontSizeOn();
    colour_bar->DrawFrameOff();
    colour_bar->DrawBackgroundOff();
    vtkNew<vtkTextProperty> title, labels;
    style_text(title, font, font_px);
    style_text(labels, font, std::max(8, font_px - 2));
    colour_bar->SetTitleTextProperty(title);
    colour_bar->SetLabelTextProperty(labels);
    colour_bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    colour_bar->SetOrientationToVertical();
    if (info_rect.w > info_rect.h * 13 / 10) {
      // wide and low: text on the left, the bar on the right
      colour_bar->SetPosition(0.55, 0.04);
      colour_bar->SetPosition2(0.42, 0.92);
    } else {
      // tall: text on top, the bar below (room for 4 lines of text and the bar's title)
      const double text_h = (4.0 * font_px * 1.3 + 14.0) / info_rect.h;
      colour_bar->SetPosition(0.08, 0.03);
      colour_bar->SetPosition2(0.8, std::max(0.3, 0.95 - text_h));
    }
    colour_bar->SetBarRatio(0.3);
    info->AddActor2D(colour_bar);
  }

  // ---------------------------------------------------------------- per frame

  [[nodiscard]] Vec2 world(const model::Snapshot& s, std::uint32_t g, const Vec2& initial) const {
    const Vec2 r = initial - spec.grains[g].centroid;
    const double c = std::cos(s.angle[g]), sn = std::sin(s.angle[g]);
    return {s.position[g].x() + c * r.x() - sn * r.y(), s.position[g].y() + sn * r.x() + c * r.y()};
  }

  /// Current position of the weak-line crossing of the breakable beam of rank r.
  [[nodiscard]] Vec2 crossing(const model::Snapshot& s, std::size_t r) const {
    const auto& beam = spec.beams[spec.breakable[r]];
    return s.position[beam.i] + cross_s[r] * (s.position[beam.j] - s.position[beam.i]);
  }

  [[nodiscard]] Vec2 tip_point(const model::Snapshot& s) const {
    const std::size_t n = spec.breakable.size();
    if (n == 0) return {spec.weak_line_x, s.tip_y};
    if (s.tip_rank >= 0 && static_cast<std::size_t>(s.tip_rank) < n)
      return crossing(s, static_cast<std::size_t>(s.tip_rank));
    const Vec2 top = crossing(s, n - 1);  // everything broken: the tip reached the top
    return {top.x(), top.y() + (spec.height - spec.beams[spec.breakable[n - 1]].y_weak)};
  }

  void check(const model::Snapshot& s) const {
    const std::size_t ng = spec.grains.size(), nb = spec.beams.size();
    if (s.position.size() != ng || s.angle.size() != ng)
      throw std::invalid_argument(fmt::format("snapshot has {} positions / {} angles for {} grains",
                                              s.position.size(), s.angle.size(), ng));
    if (s.eps.size() != nb || s.broken.size() != nb)
      throw std::invalid_argument(fmt::format("snapshot has {} eps / {} broken flags for {} beams",
                                              s.eps.size(), s.broken.size(), nb));
    if (!s.plate_centre.empty() && s.plate_centre.size() != spec.plates.size())
      throw std::invalid_argument(fmt::format("snapshot has {} plate centres for {} plates",
                                              s.plate_centre.size(), spec.plates.size()));
  }

  void place_camera(Pane& p, const Vec2& tip) {
    if (p.kind == View::bar) {
      p.cx = 0.5 * (bar_box[0] + bar_box[1]);
      p.cy = 0.5 * (bar_box[2] + bar_box[3]);
      p.scale = std::max(0.5 * (bar_box[3] - bar_box[2]), 0.5 * (bar_box[1] - bar_box[0]) / p.aspect());
    } else {
      p.scale = p.aspect() >= 1.0 ? 0.5 * opt.tip_window : 0.5 * opt.tip_window / p.aspect();
      // centred on the tip, but kept inside the bar view where the bar is larger than the window
      const double hx = p.half_width(), hy = p.scale;
      p.cx = bar_box[1] - bar_box[0] > 2.0 * hx ? std::clamp(tip.x(), bar_box[0] + hx, bar_box[1] - hx)
                                                : tip.x();
      p.cy = bar_box[3] - bar_box[2] > 2.0 * hy ? std::clamp(tip.y(), bar_box[2] + hy, bar_box[3] - hy)
                                                : tip.y();
    }
    vtkCamera* cam = p.ren->GetActiveCamera();
    cam->SetFocalPoint(p.cx, p.cy, 0.0);
    cam->SetPosition(p.cx, p.cy, 10.0);
    cam->SetViewUp(0.0, 1.0, 0.0);
    cam->SetParallelScale(p.scale);
    cam->SetClippingRange(1.0, 20.0);
  }

  void build_pane(Pane& p, const model::Snapshot& s, const Vec2& tip, double range,
                  const Pane* tip_pane) {
    const double wpp = p.wpp();
    // The close-up draws only what lies near its window (culling by grain centre, with a
    // margin of a few cells); the bar view draws everything.
    const double margin = 3.0 * spec.cell_size;
    const double lo_x = p.cx - p.half_width() - margin, hi_x = p.cx + p.half_width() + margin;
    const double lo_y = p.cy - p.scale - margin, hi_y = p.cy + p.scale + margin;
    const bool cull = p.kind == View::tip;
    const auto near = [&](const Vec2& c) {
      return !cull || (c.x() >= lo_x && c.x() <= hi_x && c.y() >= lo_y && c.y() <= hi_y);
    };

    // grains: rigidly moved polygons
    p.grains.clear();
    std::vector<Vec2> poly;
    for (std::size_t g = 0; g < spec.grains.size(); ++g) {
      if (!near(s.position[g])) continue;
      const double c = std::cos(s.angle[g]), sn = std::sin(s.angle[g]);
      poly.clear();
      for (const Vec2& v : spec.local_vertices(g))
        poly.emplace_back(s.position[g].x() + c * v.x() - sn * v.y(),
                          s.position[g].y() + sn * v.x() + c * v.y());
      p.grains.polygon(poly, kZGrains);
    }
    p.grains.commit();
    p.grains_actor->SetVisibility(!p.grains.empty());
    p.plates.clear();
    for (std::size_t k = 0; k < spec.plates.size(); ++k) {
      const Vec2 c = s.plate_centre.empty() ? spec.plates[k].centre : s.plate_centre[k];
      const double h = spec.plates[k].side / 2;
      p.plates.polygon({c + Vec2(-h, -h), c + Vec2(h, -h), c + Vec2(h, h), c + Vec2(-h, h)}, kZPlates);
    }
    p.plates.commit();

    // beams: rectangles along the current chords, coloured by the shader
    p.beams.clear();
    for (std::size_t b = 0; b < spec.beams.size(); ++b) {
      if (s.broken[b] != 0) continue;
      const auto& beam = spec.beams[b];
      if (cull && !near(s.position[beam.i]) && !near(s.position[beam.j])) continue;
      const double hw = 0.5 * std::max(opt.beam_width * beam.width, opt.min_beam_px * wpp);
      p.beams.segment(s.position[beam.i], s.position[beam.j], hw, kZBeams, s.eps[b]);
    }
    p.beams.commit();
    p.beams_actor->SetVisibility(!p.beams.empty());
    p.beams_actor->GetShaderProperty()->GetFragmentCustomUniforms()->SetUniformf(
        "crackleStrainRange", static_cast<float>(range));

    // cracks along the shared edges of broken beams (moved rigidly with grain i)
    p.cracks.clear();
    if (opt.draw_cracks) {
      const double hw = 0.5 * std::max(0.12, 2.0 * wpp);
      for (std::size_t b = 0; b < spec.beams.size(); ++b) {
        if (s.broken[b] == 0) continue;
        const auto& beam = spec.beams[b];
        if (cull && !near(s.position[beam.i])) continue;
        p.cracks.segment(world(s, beam.i, beam.edge_a), world(s, beam.i, beam.edge_b), hw, kZCracks);
      }
    }
    p.cracks.commit();
    p.cracks_actor->SetVisibility(!p.cracks.empty());

    // red dots at the broken weak-line beams
    p.dots.clear();
    p.dots_bg.clear();
    const double r = std::max(0.3 * spec.cell_size, 3.0 * wpp);
    int top_broken = -1;
    for (std::size_t k = 0; k < spec.breakable.size(); ++k) {
      if (s.broken[spec.breakable[k]] == 0) continue;
      top_broken = static_cast<int>(k);
      const Vec2 c = crossing(s, k);
      p.dots_bg.disc(c, r + std::max(0.06 * spec.cell_size, wpp), kZDotsBg);
      p.dots.disc(c, r, kZDots);
    }
    p.dots.commit();
    p.dots_bg.commit();
    p.dots_actor->SetVisibility(!p.dots.empty());
    p.dots_bg_actor->SetVisibility(!p.dots_bg.empty());

    // crack tip: a triangle pointing at the tip from the left; process zone: a bracket on
    // the right of the weak line from the tip up to the highest broken beam
    p.tip.clear();
    p.tip_bg.clear();
    p.fpz.clear();
    if (!spec.breakable.empty()) {
      const double a = std::max(0.9 * spec.cell_size, 14.0 * wpp);
      const double o = std::max(0.12 * spec.cell_size, 1.5 * wpp);
      p.tip_bg.polygon({tip + Vec2(o, 0.0), tip + Vec2(-a - o, 0.5 * a + 1.6 * o),
                        tip + Vec2(-a - o, -0.5 * a - 1.6 * o)}, kZTipBg);
      p.tip.polygon({tip, tip + Vec2(-a, 0.5 * a), tip + Vec2(-a, -0.5 * a)}, kZTip);
      if (top_broken > s.tip_rank && s.tip_rank >= 0) {
        const Vec2 hi = crossing(s, static_cast<std::size_t>(top_broken));
        const double off = std::max(0.8 * spec.cell_size, 10.0 * wpp);
        const double hw = 0.5 * std::max(0.15 * spec.cell_size, 3.0 * wpp);
        const double x = std::max(tip.x(), hi.x()) + off;
        p.fpz.segment({x, tip.y() - hw}, {x, hi.y() + hw}, hw, kZFpz);
        p.fpz.segment({x + hw, tip.y()}, {x - 0.6 * off, tip.y()}, hw, kZFpz);
        p.fpz.segment({x + hw, hi.y()}, {x - 0.6 * off, hi.y()}, hw, kZFpz);
      }
    }
    p.tip.commit();
    p.tip_bg.commit();
    p.fpz.commit();
    p.tip_actor->SetVisibility(!p.tip.empty());
    p.tip_bg_actor->SetVisibility(!p.tip_bg.empty());
    p.fpz_actor->SetVisibility(!p.fpz.empty());

    // where the close-up looks, drawn in the bar view
    p.frame.clear();
    if (p.kind == View::bar && tip_pane != nullptr) {
      const Vec2 half(tip_pane->half_width(), tip_pane->scale);
      p.frame.frame(Vec2(tip_pane->cx, tip_pane->cy) - half, Vec2(tip_pane->cx, tip_pane->cy) + half,
                    0.75 * wpp, kZFrame);
    }
    p.frame.commit();
    p.frame_actor->SetVisibility(!p.frame.empty());

    // scale bar in l_p: top left in the bar view, bottom left in the close-up
    const double vis_w = 2.0 * p.half_width();
    const double len = nice_floor((p.kind == View::bar ? 0.12 : 0.3) * vis_w);
    const double x0 = p.cx - p.half_width() + 12.0 * wpp;
    const double y0 = p.kind == View::bar ? p.cy + p.scale - (font_px + 6.0) * wpp
                                          : p.cy - p.scale + (font_px + 8.0) * wpp;
    const std::string label = format_length(len);
    p.scale_bar.clear();
    p.scale_bg.clear();
    const double hw = 2.0 * wpp, tick = 0.5 * font_px * wpp;
    p.scale_bar.segment({x0, y0}, {x0 + len, y0}, hw, kZScale);
    p.scale_bar.segment({x0 + hw, y0 - tick}, {x0 + hw, y0 + tick}, hw, kZScale);
    p.scale_bar.segment({x0 + len - hw, y0 - tick}, {x0 + len - hw, y0 + tick}, hw, kZScale);
    const double label_w = (0.62 * font_px * static_cast<double>(label.size()) + 8.0) * wpp;
    const double pad = 6.0 * wpp;
    p.scale_bg.polygon({{x0 - pad, y0 - tick - pad}, {x0 + len + label_w + pad, y0 - tick - pad},
                        {x0 + len + label_w + pad, y0 + tick + pad}, {x0 - pad, y0 + tick + pad}},
                       kZScaleBg);
    p.scale_bar.commit();
    p.scale_bg.commit();
    p.scale_bg_actor->SetVisibility(p.kind == View::tip);
    p.scale_label->SetInput(label.c_str());
    p.scale_label->SetPosition((x0 + len + 6.0 * wpp - (p.cx - p.half_width())) / wpp,
                               (y0 - (p.cy - p.scale)) / wpp);
  }

  void update_charts(const model::Snapshot& s) {
    // F(t): decimate long histories to at most ~4000 points, keeping each bucket's extremes
    const auto& f = s.force;
    std::vector<std::pair<float, float>> pts;
    const std::size_t max_pts = 4000;
    if (f.size() <= max_pts) {
      for (const auto& x : f) pts.emplace_back(static_cast<float>(x.t), static_cast<float>(x.f_elastic + x.f_damping));
    } else {
      const std::size_t buckets = max_pts / 2;
      for (std::size_t k = 0; k < buckets; ++k) {
        const std::size_t lo = k * f.size() / buckets, hi = (k + 1) * f.size() / buckets;
        std::size_t imin = lo, imax = lo;
        for (std::size_t i = lo; i < hi; ++i) {
          const double v = f[i].f_elastic + f[i].f_damping;
          if (v < f[imin].f_elastic + f[imin].f_damping) imin = i;
          if (v > f[imax].f_elastic + f[imax].f_damping) imax = i;
        }
        for (std::size_t i : {std::min(imin, imax), std::max(imin, imax)})
          pts.emplace_back(static_cast<float>(f[i].t), static_cast<float>(f[i].f_elastic + f[i].f_damping));
      }
    }
    while (pts.size() < 2) pts.emplace_back(static_cast<float>(s.t), 0.0F);  // a line needs 2 points
    force_t->SetNumberOfTuples(static_cast<vtkIdType>(pts.size()));
    force_f->SetNumberOfTuples(static_cast<vtkIdType>(pts.size()));
    double fmin = 0.0, fmax = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      force_t->SetValue(static_cast<vtkIdType>(i), pts[i].first);
      force_f->SetValue(static_cast<vtkIdType>(i), pts[i].second);
      fmin = std::min(fmin, static_cast<double>(pts[i].second));
      fmax = std::max(fmax, static_cast<double>(pts[i].second));
    }
    force_t->Modified();
    force_f->Modified();
    force_table->Modified();
    const auto& last = f.empty() ? model::ForceSample{} : f.back();
    point_t->SetValue(0, static_cast<float>(f.empty() ? s.t : last.t));
    point_f->SetValue(0, static_cast<float>(last.f_elastic + last.f_damping));
    point_t->Modified();
    point_f->Modified();
    point_table->Modified();
    // Axis ranges: VTK's charts shift/scale the plot data when an axis minimum is far from
    // zero relative to the range or the range is beyond 1e±10, and apply a changed shift one
    // frame late. Keep minima at 0 (or a sizeable negative value) and ranges sane so the
    // shift/scale never changes and every frame depends on its snapshot only.
    const double tmax = std::max(s.t, f.empty() ? 0.0 : f.back().t);
    force_chart.chart->GetAxis(vtkAxis::BOTTOM)->SetRange(0.0, tmax > 1e-6 ? nice_ceil(tmax) : 1.0);
    double ylo = 0.0, yhi = 1.0;
    const double span = fmax - fmin;
    if (span > 1e-9) {
      yhi = fmax > 0.0 ? fmax + 0.08 * span : 0.05 * span;
      ylo = fmin < 0.0 ? -std::max(0.05 * span, 1.05 * -fmin) : 0.0;
    }
    force_chart.chart->GetAxis(vtkAxis::LEFT)->SetRange(ylo, yhi);

    // damage along the weak line: raw 0/1 and a running average over ±k beams
    const std::size_t n = spec.breakable.size();
    const std::size_t rows = std::max<std::size_t>(n, 1);
    for (vtkFloatArray* a : {raw_y, raw_d, avg_y, avg_d}) a->SetNumberOfTuples(static_cast<vtkIdType>(rows));
    if (n == 0) {
      for (vtkFloatArray* a : {raw_y, raw_d, avg_y, avg_d}) a->SetValue(0, 0.0F);
    }
    const std::size_t k = std::max<std::size_t>(1, n / 50);
    std::vector<double> cum(n + 1, 0.0);
    for (std::size_t r = 0; r < n; ++r) cum[r + 1] = cum[r] + (s.broken[spec.breakable[r]] != 0 ? 1.0 : 0.0);
    for (std::size_t r = 0; r < n; ++r) {
      const auto y = static_cast<float>(spec.beams[spec.breakable[r]].y_weak);
      const auto id = static_cast<vtkIdType>(r);
      raw_y->SetValue(id, y);
      raw_d->SetValue(id, s.broken[spec.breakable[r]] != 0 ? 1.0F : 0.0F);
      const std::size_t lo = r >= k ? r - k : 0, hi = std::min(n, r + k + 1);
      avg_y->SetValue(id, y);
      avg_d->SetValue(id, static_cast<float>((cum[hi] - cum[lo]) / static_cast<double>(hi - lo)));
    }
    tip_y->SetNumberOfTuples(2);
    tip_d->SetNumberOfTuples(2);
    tip_y->SetValue(0, static_cast<float>(s.tip_y));
    tip_y->SetValue(1, static_cast<float>(s.tip_y));
    tip_d->SetValue(0, -0.05F);
    tip_d->SetValue(1, 1.1F);
    for (vtkFloatArray* a : {raw_y, raw_d, avg_y, avg_d, tip_y, tip_d}) a->Modified();
    raw_table->Modified();
    avg_table->Modified();
    tip_table->Modified();

    // vtkChartXY lays the plot area out from the axes' tick labels as of their last Update();
    // update them now so that the layout matches this frame and not the previous one (which
    // would make a frame depend on the frame rendered before it).
    for (ChartPane* c : {&force_chart, &damage_chart})
      for (int a : {vtkAxis::LEFT, vtkAxis::BOTTOM}) c->chart->GetAxis(a)->Update();
  }

  void update_info(const model::Snapshot& s, double range) {
    std::size_t broken = 0;
    for (std::uint32_t b : spec.breakable) broken += s.broken[b] != 0 ? 1 : 0;
    info_text->SetInput(fmt::format("t = {:.6g} \u03c4\nstep {}\ndeflection {:.4g} l\u209a\n"
                                    "broken {} / {}",
                                    s.t, s.step, s.deflection, broken, spec.breakable.size())
                            .c_str());
    ctf->RemoveAllPoints();
    for (const auto& stop : strain_colour_stops())
      ctf->AddRGBPoint(static_cast<double>(stop.s) * range, static_cast<double>(stop.rgb[0]),
                       static_cast<double>(stop.rgb[1]), static_cast<double>(stop.rgb[2]));
  }

  double render(const model::Snapshot& s, std::vector<std::uint8_t>& out, Vec2& tip_out,
                FrameTiming& timing) {
    using clock = std::chrono::steady_clock;
    const auto ms = [](clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
    const auto t0 = clock::now();
    check(s);
    context.make_current();
    double range = strain_range(s.eps, s.broken, opt.strain_range);
    if (!(opt.strain_range > 0.0)) range = round_up_2(range);  // readable colour-bar labels
    const Vec2 tip = tip_point(s);
    tip_out = tip;
    Pane* tip_pane = nullptr;
    for (auto& p : panes) {
      place_camera(*p, tip);
      if (p->kind == View::tip) tip_pane = p.get();
    }
    for (auto& p : panes) build_pane(*p, s, tip, range, tip_pane);
    update_charts(s);
    update_info(s, range);

    const auto t1 = clock::now();
    window->Render();
    const auto t2 = clock::now();
    const int W = opt.width, H = opt.height;
    if (window->GetPixelData(0, 0, W - 1, H - 1, 0, pixels, 0) != VTK_OK)
      throw RenderError("reading back the frame (glReadPixels on VTK's render framebuffer) failed");
    // GL rows run bottom-up; frames are stored top row first.
    out.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H) * 3);
    const std::size_t row = static_cast<std::size_t>(W) * 3;
    const unsigned char* src = pixels->GetPointer(0);
    for (int y = 0; y < H; ++y)
      std::memcpy(out.data() + static_cast<std::size_t>(H - 1 - y) * row,
                  src + static_cast<std::size_t>(y) * row, row);
    const auto t3 = clock::now();
    timing = {ms(t1 - t0), ms(t2 - t1), ms(t3 - t2)};
    return range;
  }

  [[nodiscard]] std::optional<Pixel> project(View kind, const Vec2& w) const {
    for (const auto& p : panes) {
      if (p->kind != kind) continue;
      const double wpp = p->wpp();
      const double x = p->rect.x0 + (w.x() - (p->cx - p->half_width())) / wpp;
      const double y_up = p->rect.y0 + (w.y() - (p->cy - p->scale)) / wpp;
      if (x < p->rect.x0 || x >= p->rect.x0 + p->rect.w || y_up < p->rect.y0 ||
          y_up >= p->rect.y0 + p->rect.h)
        return std::nullopt;
      return Pixel{x, opt.height - y_up};
    }
    return std::nullopt;
  }
};

FrameRenderer::FrameRenderer(const RenderOptions& options, const model::Specimen& specimen)
    : options_(options) {
  if (options.width < 64 || options.height < 64 || options.width > 8192 || options.height > 8192)
    throw std::invalid_argument(fmt::format("render size {}x{} outside 64..8192 px", options.width,
                                            options.height));
  if (!(options.tip_window > 0.0)) throw std::invalid_argument("render tip_window must be > 0");
  if (options.strain_range < 0.0) throw std::invalid_argument("render strain_range must be >= 0");
  if (!(options.beam_width > 0.0) || options.min_beam_px < 0.0)
    throw std::invalid_argument("render beam_width must be > 0 and min_beam_px >= 0");
  impl_ = std::make_unique<Impl>(options, specimen);
}

FrameRenderer::~FrameRenderer() = default;

std::vector<std::uint8_t> FrameRenderer::render_rgb(const model::Snapshot& snapshot) {
  last_range_ = impl_->render(snapshot, frame_, last_tip_, timing_);
  return frame_;
}

void FrameRenderer::write_png(const std::filesystem::path& path) const {
  if (frame_.empty()) throw RenderError("write_png: no frame rendered yet");
  const int W = options_.width, H = options_.height;
  vtkNew<vtkImageData> image;
  image->SetDimensions(W, H, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(image->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(W) * 3;
  for (int y = 0; y < H; ++y)  // vtkImageData rows run bottom-up
    std::memcpy(dst + static_cast<std::size_t>(y) * row,
                frame_.data() + static_cast<std::size_t>(H - 1 - y) * row, row);
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(path.string().c_str());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(path))
    throw RenderError("cannot write PNG " + path.string());
}

std::vector<std::uint8_t> read_png_rgb(const std::filesystem::path& path, int width, int height) {
  if (!std::filesystem::exists(path)) throw RenderError("cannot read PNG " + path.string() + ": no such file");
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(path.string().c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int dims[3] = {0, 0, 0};
  image->GetDimensions(dims);
  if (reader->GetErrorCode() != 0 || dims[0] != width || dims[1] != height || image->GetNumberOfScalarComponents() != 3 ||
      image->GetScalarType() != VTK_UNSIGNED_CHAR)
    throw RenderError(fmt::format("cannot read PNG {}: expected an RGB image of {} x {}, found {} x {} with {} components",
                                  path.string(), width, height, dims[0], dims[1], image->GetNumberOfScalarComponents()));
  const auto* src = static_cast<const unsigned char*>(image->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> rgb(row * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)  // vtkImageData rows run bottom-up
    std::memcpy(rgb.data() + static_cast<std::size_t>(height - 1 - y) * row, src + static_cast<std::size_t>(y) * row, row);
  return rgb;
}

std::optional<Pixel> FrameRenderer::project(View pane, const Vec2& p) const {
  return impl_->project(pane, p);
}

std::string FrameRenderer::gl_info() const {
  return impl_->context.gl_version() + " / " + impl_->context.gl_renderer();
}

}  // namespace crackle::render
