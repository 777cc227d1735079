// render/viewer.cpp
#include "render/viewer.hpp"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLineSource.h>
#include <vtkLookupTable.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>
#include <vector>

#include "render/detail/png_capture.hpp"
#include "render/detail/vtk_convert.hpp"

namespace beatsim::render {
namespace fs = std::filesystem;

namespace {

std::string number(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Camera rotation with the left button; with Ctrl held, the left button drags the stylus in the
// view plane instead, and our key bindings replace VTK's single-letter defaults.
class StylusStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static StylusStyle* New();
  vtkTypeMacro(StylusStyle, vtkInteractorStyleTrackballCamera)

      InteractiveStylus* stylus = nullptr;
  Viewer::KeyHandler on_key;

  void OnChar() override {}  // no wireframe/fly-to/exit letters: keys are ours (OnKeyPress)
  void OnKeyPress() override {
    const std::string key = GetInteractor()->GetKeySym() ? GetInteractor()->GetKeySym() : "";
    const SessionKey k =
        stylus ? stylus->key(key) : (key == "q" || key == "Escape" ? SessionKey::quit : SessionKey::none);
    if (on_key) on_key(key, k);
    if (k == SessionKey::quit) GetInteractor()->TerminateApp();
  }
  void OnLeftButtonDown() override {
    if (stylus && GetInteractor()->GetControlKey()) {
      dragging_ = true;
      stylus->set_button(true);
      return;
    }
    vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override {
    if (dragging_) {
      dragging_ = false;
      stylus->set_button(false);
      return;
    }
    vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
  }
  void OnMouseMove() override {
    if (!dragging_) return vtkInteractorStyleTrackballCamera::OnMouseMove();
    vtkRenderWindowInteractor* rwi = GetInteractor();
    const int* now = rwi->GetEventPosition();
    const int* before = rwi->GetLastEventPosition();
    vtkRenderer* ren = rwi->FindPokedRenderer(now[0], now[1]);
    if (ren == nullptr) return;
    vtkCamera* cam = ren->GetActiveCamera();
    Eigen::Vector3d pos, focal, up;
    cam->GetPosition(pos.data());
    cam->GetFocalPoint(focal.data());
    cam->GetViewUp(up.data());
    const Eigen::Vector3d forward = (focal - pos).normalized();
    const Eigen::Vector3d right = forward.cross(up).normalized();
    const Eigen::Vector3d true_up = right.cross(forward);
    // mm per pixel at the stylus depth: the view frustum's height there over the window height.
    const double depth = std::max(1e-3, (stylus->position() - pos).dot(forward));
    const double mm_per_px = 2 * depth * std::tan(cam->GetViewAngle() * M_PI / 360) / ren->GetSize()[1];
    stylus->drag(right, true_up, (now[0] - before[0]) * mm_per_px, (now[1] - before[1]) * mm_per_px);
  }

 private:
  bool dragging_ = false;
};
vtkStandardNewMacro(StylusStyle);

vtkSmartPointer<vtkActor> sphere_actor(double radius, double r, double g, double b) {
  vtkNew<vtkSphereSource> src;
  src->SetRadius(radius);
  src->SetThetaResolution(16);
  src->SetPhiResolution(12);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(src->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  return actor;
}

// Every edge is used exactly twice, once in each direction (a closed, consistently wound surface).
bool is_closed(const Eigen::MatrixX3i& t) {
  if (t.rows() == 0) return false;
  std::vector<std::pair<int, int>> half;
  half.reserve(static_cast<std::size_t>(3 * t.rows()));
  for (Eigen::Index f = 0; f < t.rows(); ++f)
    for (int k = 0; k < 3; ++k) half.emplace_back(t(f, k), t(f, (k + 1) % 3));
  std::sort(half.begin(), half.end());
  if (std::adjacent_find(half.begin(), half.end()) != half.end()) return false;  // an edge used twice one way
  for (const auto& [a, b] : half)
    if (!std::binary_search(half.begin(), half.end(), std::make_pair(b, a))) return false;
  return true;
}

}  // namespace

struct Viewer::Impl {
  ViewerOptions opt;
  bool closed = false;
  Eigen::Index vertices = 0;
  double lo = 0, hi = 0;
  bool auto_range = true;
  bool rendered = false;
  bool warning = false;
  std::string force_text = "force - N";
  HudInfo last_hud;

  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkPolyData> surface;
  vtkSmartPointer<vtkPoints> points;
  vtkNew<vtkDoubleArray> scalars;
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkPolyDataMapper> surface_mapper;
  vtkNew<vtkActor> surface_actor;
  vtkNew<vtkScalarBarActor> bar;

  vtkNew<vtkPolyData> dots;
  vtkNew<vtkUnsignedCharArray> dot_valid;
  vtkNew<vtkLookupTable> dot_lut;
  vtkNew<vtkGlyph3DMapper> dot_mapper;  // instanced spheres: no glyph filter re-runs per frame
  vtkNew<vtkActor> dot_actor;

  vtkSmartPointer<vtkActor> tip, proxy;
  vtkNew<vtkLineSource> shaft;
  vtkNew<vtkActor> shaft_actor;
  vtkNew<vtkActor> arrow;
  vtkNew<vtkMatrix4x4> arrow_matrix;

  vtkNew<vtkTextActor> hud, alarm;
  vtkNew<vtkPolyData> path;
  vtkNew<vtkActor> path_actor;

  explicit Impl(const Surface& s, const ViewerOptions& o) : opt(o), vertices(s.vertices.rows()) {
    if (o.width < 64 || o.height < 64 || o.width > 8192 || o.height > 8192)
      throw std::invalid_argument("viewer size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                                  ": must lie in [64, 8192] pixels");
    if (!(o.force_mm_per_N > 0) || !std::isfinite(o.force_mm_per_N) || !(o.dot_radius_mm > 0))
      throw std::invalid_argument("viewer: force_mm_per_N and dot_radius_mm must be positive");
    if (std::isnan(o.safe_force_N) || o.safe_force_N <= 0)
      throw std::invalid_argument("viewer: the safe force limit must be positive (N)");
    auto_range = !(o.scalar_hi > o.scalar_lo);
    lo = auto_range ? 0.0 : o.scalar_lo;
    hi = auto_range ? 1e-9 : o.scalar_hi;
    detail::check_finite(s.vertices, "viewer: surface vertices");

    window->SetSize(o.width, o.height);
    window->SetOffScreenRendering(o.offscreen ? 1 : 0);
    window->SetMultiSamples(0);  // deterministic pixels for golden images
    window->SetWindowName(o.title.c_str());
    window->AddRenderer(renderer);
    renderer->SetBackground(0.12, 0.13, 0.16);

    points = detail::to_vtk_points(s.vertices);
    surface->SetPoints(points);
    surface->SetPolys(detail::to_vtk_triangles(s.triangles, s.vertices.rows(), "viewer surface"));
    scalars->SetName(o.colour_by == ColourBy::displacement ? "displacement_magnitude" : "von_mises");
    scalars->SetNumberOfComponents(1);
    scalars->SetNumberOfTuples(vertices);
    scalars->FillValue(0.0);
    surface->GetPointData()->SetScalars(scalars);
    lut->SetHueRange(0.667, 0.0);  // blue (low) to red (high)
    lut->SetNumberOfTableValues(256);
    lut->Build();
    surface_mapper->SetInputData(surface);
    surface_mapper->SetLookupTable(lut);
    surface_mapper->SetScalarRange(lo, hi);
    surface_mapper->ScalarVisibilityOn();
    surface_actor->SetMapper(surface_mapper);
    surface_actor->GetProperty()->SetInterpolationToFlat();
    // A closed surface (every edge shared by two triangles, wound outwards) hides its back faces
    // behind its front ones: culling them halves what the rasteriser (llvmpipe under Xvfb) fills.
    // An open one (a top face alone) stays visible from both sides.
    closed = is_closed(s.triangles);
    surface_actor->GetProperty()->SetBackfaceCulling(closed ? 1 : 0);
    renderer->AddActor(surface_actor);
    bar->SetLookupTable(lut);
    bar->SetTitle(o.colour_by == ColourBy::displacement ? "|u| (mm)" : "von Mises (MPa)");
    bar->SetNumberOfLabels(5);
    bar->UnconstrainedFontSizeOn();
    bar->GetTitleTextProperty()->SetFontSize(14);
    bar->GetLabelTextProperty()->SetFontSize(12);
    bar->SetMaximumWidthInPixels(90);
    bar->SetPosition(0.88, 0.15);
    bar->SetWidth(0.1);
    bar->SetHeight(0.7);
    renderer->AddActor2D(bar);

    // Dots: a sphere instanced at each tracked point, coloured by validity (0 red, 1 white).
    dots->SetPoints(vtkNew<vtkPoints>());
    dot_valid->SetName("valid");
    dots->GetPointData()->SetScalars(dot_valid);
    dot_lut->SetNumberOfTableValues(2);
    dot_lut->SetTableValue(0, 0.95, 0.15, 0.15);
    dot_lut->SetTableValue(1, 0.97, 0.97, 0.97);  // valid: white, readable on any colour of the map
    dot_lut->SetTableRange(0, 1);                 // no Build(): it would overwrite the two colours
    vtkNew<vtkSphereSource> dot_src;
    dot_src->SetRadius(o.dot_radius_mm);
    dot_src->SetThetaResolution(10);
    dot_src->SetPhiResolution(8);
    dot_mapper->SetSourceConnection(dot_src->GetOutputPort());
    dot_mapper->SetInputData(dots);
    dot_mapper->ScalingOff();
    dot_mapper->OrientOff();
    dot_mapper->SetLookupTable(dot_lut);
    dot_mapper->SetColorModeToMapScalars();  // unsigned char 0/1 are flags, not RGB
    dot_mapper->SetScalarModeToUsePointData();
    dot_mapper->SetScalarRange(0, 1);
    dot_mapper->ScalarVisibilityOn();
    dot_actor->SetMapper(dot_mapper);
    dot_actor->VisibilityOff();
    renderer->AddActor(dot_actor);

    tip = sphere_actor(1.5, 0.85, 0.85, 0.9);
    proxy = sphere_actor(1.2, 1.0, 0.85, 0.1);
    vtkNew<vtkPolyDataMapper> shaft_mapper;
    shaft_mapper->SetInputConnection(shaft->GetOutputPort());
    shaft_actor->SetMapper(shaft_mapper);
    shaft_actor->GetProperty()->SetColor(0.7, 0.7, 0.75);
    shaft_actor->GetProperty()->SetLineWidth(4);
    vtkNew<vtkArrowSource> arrow_src;
    arrow_src->SetTipResolution(16);
    arrow_src->SetShaftResolution(12);
    vtkNew<vtkPolyDataMapper> arrow_mapper;
    arrow_mapper->SetInputConnection(arrow_src->GetOutputPort());
    arrow->SetMapper(arrow_mapper);
    arrow->SetUserMatrix(arrow_matrix);
    arrow->GetProperty()->SetColor(1.0, 0.6, 0.1);
    for (vtkActor* a : {tip.Get(), proxy.Get(), shaft_actor.Get(), arrow.Get()}) {
      a->VisibilityOff();
      renderer->AddActor(a);
    }

    vtkNew<vtkPolyDataMapper> path_mapper;
    path_mapper->SetInputData(path);
    path_actor->SetMapper(path_mapper);
    path_actor->GetProperty()->SetColor(0.6, 0.9, 1.0);
    path_actor->GetProperty()->SetLineWidth(2);
    path_actor->VisibilityOff();
    renderer->AddActor(path_actor);

    hud->GetTextProperty()->SetFontSize(16);
    hud->GetTextProperty()->SetColor(0.95, 0.95, 0.95);
    hud->SetDisplayPosition(10, 10);
    renderer->AddActor2D(hud);
    alarm->GetTextProperty()->SetFontSize(24);
    alarm->GetTextProperty()->SetBold(1);
    alarm->GetTextProperty()->SetColor(1.0, 0.2, 0.2);
    alarm->GetTextProperty()->SetJustificationToCentered();
    alarm->SetDisplayPosition(o.width / 2, o.height - 40);
    alarm->VisibilityOff();
    renderer->AddActor2D(alarm);
    set_hud({});

    // An oblique view of the whole surface: from the +z side (cameras look down on it), tilted.
    renderer->ResetCamera(surface->GetBounds());
    vtkCamera* cam = renderer->GetActiveCamera();
    cam->Elevation(-35);
    cam->OrthogonalizeViewUp();
    renderer->ResetCamera(surface->GetBounds());
    cam->Zoom(1.15);
  }

  void set_hud(const HudInfo& h) {
    last_hud = h;
    const std::string line = "vision " + number(h.vision_fps, 1) + " fps | FEM " + number(h.fem_hz, 1) +
                             " Hz | haptic " + number(h.haptic_hz, 0) + " Hz | " + force_text + " (arrow " +
                             number(opt.force_mm_per_N, 0) + " mm/N)" +
                             (h.status.empty() ? "" : " | " + h.status);
    hud->SetInput(line.c_str());
  }
};

Viewer::Viewer(const Surface& surface, const ViewerOptions& options)
    : impl_(std::make_unique<Impl>(surface, options)) {}
Viewer::~Viewer() = default;

void Viewer::set_surface(const Eigen::MatrixX3d& positions, const Eigen::VectorXd& values) {
  Impl& m = *impl_;
  if (positions.rows() != m.vertices || values.size() != m.vertices)
    throw std::invalid_argument("viewer: set_surface needs " + std::to_string(m.vertices) +
                                " positions and values, got " + std::to_string(positions.rows()) + " and " +
                                std::to_string(values.size()));
  if (!positions.allFinite()) throw std::invalid_argument("viewer: a surface position is not finite");
  detail::copy_into(m.points, positions);  // in place: same vtkPoints, Modified()
  double* s = m.scalars->GetPointer(0);
  double mx = 0;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    s[i] = std::isfinite(values(i)) ? values(i) : m.lo;
    mx = std::max(mx, s[i]);
  }
  m.scalars->Modified();
  if (m.auto_range && mx > m.hi) {
    m.hi = mx;
    m.surface_mapper->SetScalarRange(m.lo, m.hi);
    m.lut->SetTableRange(m.lo, m.hi);
  }
  m.surface->Modified();
}

void Viewer::set_dots(const Eigen::MatrixX3d& d, const std::vector<std::uint8_t>& valid) {
  Impl& m = *impl_;
  if (valid.size() != static_cast<size_t>(d.rows()))
    throw std::invalid_argument("viewer: " + std::to_string(valid.size()) + " validity flags for " +
                                std::to_string(d.rows()) + " dots");
  if (!d.allFinite())
    throw std::invalid_argument("viewer: a dot position is not finite (mark it invalid instead)");
  vtkPoints* p = m.dots->GetPoints();
  if (p->GetNumberOfPoints() != d.rows()) {
    p->SetNumberOfPoints(d.rows());
    m.dot_valid->SetNumberOfTuples(d.rows());
  }
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    p->SetPoint(i, d(i, 0), d(i, 1), d(i, 2));
    m.dot_valid->SetValue(i, valid[static_cast<size_t>(i)] ? 1 : 0);
  }
  p->Modified();
  m.dot_valid->Modified();
  m.dots->Modified();
  m.dot_actor->SetVisibility(d.rows() > 0);
}

void Viewer::set_tool(const ToolState& t) {
  Impl& m = *impl_;
  const bool ok = t.visible && t.stylus.allFinite() && t.proxy.allFinite() && t.force_N.allFinite();
  for (vtkActor* a : {m.tip.Get(), m.proxy.Get(), m.shaft_actor.Get()}) a->SetVisibility(ok);
  const double f = ok ? t.force_N.norm() : 0;
  m.warning = f > m.opt.safe_force_N;
  m.force_text = "force " + number(ok ? f : std::nan(""), 2) + " N";
  if (ok) {
    m.tip->SetPosition(t.stylus.x(), t.stylus.y(), t.stylus.z());
    m.proxy->SetPosition(t.proxy.x(), t.proxy.y(), t.proxy.z());
    m.proxy->SetVisibility(t.contact);
    m.shaft->SetPoint1(t.stylus.data());
    const Eigen::Vector3d top = t.stylus + Eigen::Vector3d(0, 0, 40);
    m.shaft->SetPoint2(top.data());
  }
  // vtkArrowSource points along +x from 0 to 1: scale by |F| * mm_per_N, rotate +x onto F.
  if (ok && f > 1e-6) {
    const double len = f * m.opt.force_mm_per_N;
    const Eigen::Matrix3d R =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), t.force_N / f).toRotationMatrix();
    const Eigen::Matrix3d A =
        R * Eigen::DiagonalMatrix<double, 3>(len, std::max(len, 4.0), std::max(len, 4.0));
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m.arrow_matrix->SetElement(r, c, A(r, c));
      m.arrow_matrix->SetElement(r, 3, t.stylus(r));
    }
    m.arrow_matrix->Modified();
    m.arrow->Modified();
    m.arrow->GetProperty()->SetColor(m.warning ? 1.0 : 1.0, m.warning ? 0.15 : 0.6, m.warning ? 0.15 : 0.1);
    m.arrow->VisibilityOn();
  } else {
    m.arrow->VisibilityOff();
  }
  if (m.warning) {
    const std::string text =
        "FORCE " + number(f, 2) + " N ABOVE SAFE LIMIT " + number(m.opt.safe_force_N, 2) + " N";
    m.alarm->SetInput(text.c_str());
  }
  m.alarm->SetVisibility(m.warning);
  m.set_hud(m.last_hud);
}

void Viewer::set_hud(const HudInfo& hud) { impl_->set_hud(hud); }

void Viewer::set_path(const Eigen::MatrixX3d& p) {
  Impl& m = *impl_;
  if (!p.allFinite()) throw std::invalid_argument("viewer: a path point is not finite");
  m.path->SetPoints(detail::to_vtk_points(p));
  vtkNew<vtkCellArray> line;
  line->InsertNextCell(static_cast<int>(p.rows()));
  for (vtkIdType i = 0; i < p.rows(); ++i) line->InsertCellPoint(i);
  m.path->SetLines(line);
  m.path->Modified();
  m.path_actor->SetVisibility(p.rows() > 1);
}

bool Viewer::force_warning() const { return impl_->warning; }

void Viewer::render() {
  Impl& m = *impl_;
  if (!m.rendered) {
    // The first frame draws every actor once, so the shaders of those that appear later (the
    // arrow on contact, the warning, the path) are compiled now: with llvmpipe a compile costs
    // ~100 ms of CPU, which would otherwise land on a frame mid-session.
    std::vector<std::pair<vtkProp*, int>> shown;
    for (vtkProp* p : {static_cast<vtkProp*>(m.tip), static_cast<vtkProp*>(m.proxy),
                       static_cast<vtkProp*>(m.shaft_actor), static_cast<vtkProp*>(m.arrow),
                       static_cast<vtkProp*>(m.alarm), static_cast<vtkProp*>(m.dot_actor)}) {
      shown.emplace_back(p, p->GetVisibility());
      p->VisibilityOn();
    }
    m.window->Render();
    for (const auto& [p, v] : shown) p->SetVisibility(v);
  }
  m.window->Render();
  impl_->window->WaitForCompletion();  // glFinish: a frame's time includes the GPU's work
  impl_->rendered = true;
}

void Viewer::screenshot(const fs::path& png) {
  if (!impl_->rendered) render();
  detail::write_window_png(impl_->window, png);
}

fs::path Viewer::save_frame(const fs::path& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  const fs::path file = dir / name;
  screenshot(file);
  return file;
}

void Viewer::run(InteractiveStylus* stylus, const std::function<bool()>& tick, const KeyHandler& on_key,
                 double period_s) {
  Impl& m = *impl_;
  if (m.opt.offscreen)
    throw std::invalid_argument("viewer: run() needs an on-screen window (drop --offscreen)");
  if (!(period_s > 0) || !std::isfinite(period_s))
    throw std::invalid_argument("viewer: the frame period must be > 0");
  vtkNew<vtkRenderWindowInteractor> interactor;
  interactor->SetRenderWindow(m.window);
  vtkNew<StylusStyle> style;
  style->stylus = stylus;
  style->on_key = on_key;
  interactor->SetInteractorStyle(style);
  interactor->Initialize();
  struct TimerData {
    const std::function<bool()>* tick;
    vtkRenderWindowInteractor* interactor;
    Viewer* viewer;
  } data{&tick, interactor, this};
  vtkNew<vtkCallbackCommand> timer;
  timer->SetClientData(&data);
  timer->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
    auto* d = static_cast<TimerData*>(client);
    if (!(*d->tick)()) {
      d->interactor->TerminateApp();
      return;
    }
    d->viewer->render();
  });
  interactor->AddObserver(vtkCommand::TimerEvent, timer);
  interactor->CreateRepeatingTimer(static_cast<unsigned long>(std::max(1.0, period_s * 1000)));
  render();
  interactor->Start();
  interactor->RemoveObserver(timer);
}

Eigen::VectorXd displacement_magnitude(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& positions) {
  if (rest.rows() != positions.rows())
    throw std::invalid_argument("displacement_magnitude: " + std::to_string(rest.rows()) + " rest and " +
                                std::to_string(positions.rows()) + " current positions");
  return (positions - rest).rowwise().norm();
}

}  // namespace beatsim::render
