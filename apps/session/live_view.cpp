#include "apps/session/live_view.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "render/interactive_stylus.hpp"
#include "render/session.hpp"

namespace beatsim::session {
namespace {

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

render::ViewerOptions viewer_options(const LiveViewOptions& a, const mesh::Scene& scene) {
  render::ViewerOptions opt;
  opt.offscreen = a.offscreen;
  opt.width = a.width;
  opt.height = a.height;
  opt.safe_force_N = a.safe_limit;
  opt.scalar_lo = 0;
  opt.scalar_hi = 3;  // mm: fixed colours across a session and a movie
  opt.title = "beatsim view: " + scene.name;
  return opt;
}

}  // namespace

void FrameTimes::add(double wall_s, double cpu_s) {
  if (first_ms < 0) {
    first_ms = 1e3 * wall_s;
    return;
  }
  wall_ms.push_back(1e3 * wall_s);
  cpu_ms.push_back(1e3 * cpu_s);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

SessionSnapshot first_snapshot(SessionRunner& runner) {
  SessionSnapshot snap;
  while (!runner.snapshot(snap) || snap.surface.empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return snap;
}

struct LiveView::Interactive {
  Interactive(double top_z, double radius)
      : stylus({0, 0, top_z + 10}, 0.5, {radius + 10, radius + 10, 40}) {}
  render::InteractiveStylus stylus;
  std::optional<render::SessionRecorder> rec;
  int recorded = 0;
  render::StylusToggles applied;  // the modes handed to the loop (c and f switch them)
};

LiveView::LiveView(SessionRunner& runner, const mesh::TetMesh& mesh, const mesh::Scene& scene,
                   const LiveViewOptions& options, haptic::InputDevice* input, double top_z,
                   double beat_radius)
    : runner_(runner),
      scene_(scene),
      options_(options),
      input_(input),
      top_z_(top_z),
      beat_radius_(beat_radius),
      snap_(first_snapshot(runner)),
      frame_(mesh, snap_, scene),
      viewer_(std::make_unique<render::Viewer>(frame_.rest, viewer_options(options, scene))) {}

LiveView::~LiveView() = default;

// One frame: snapshot -> viewer; returns the tool drawn (its force is what is recorded). The tool
// and the HUD show what the loop did (the keys switch the loop itself).
render::ToolState LiveView::draw(const std::string& extra) {
  runner_.snapshot(snap_);
  const render::ToolState tool = frame_.update(snap_, false, false);
  viewer_->set_surface(frame_.positions, frame_.magnitude);
  viewer_->set_dots(frame_.dots, frame_.valid);
  viewer_->set_tool(tool);
  std::string status = "t " + std::to_string(snap_.time).substr(0, 5) + " s | " +
                       loop_mode_text(snap_, scene_) + (snap_.watchdog ? " | WATCHDOG" : "") + extra;
  viewer_->set_hud({snap_.vision_fps, snap_.fem_hz, snap_.haptic_hz, status});
  return tool;
}

void LiveView::run_offscreen(const std::map<std::string, std::string>& meta, const std::string& device_name) {
  const LiveViewOptions& a = options_;
  std::optional<render::SessionRecorder> rec;
  if (!a.record.empty()) rec.emplace(a.record, frame_.rest, meta, render::SessionRecorder::Samples::external);
  const double shot_time = a.time >= 0 ? a.time : a.duration / 2;
  bool shot_done = a.screenshot.empty(), warned = false;
  int f = 0;       // frames written (distinct session times)
  long drawn = 0;  // frames drawn, for the pacing
  const auto start = std::chrono::steady_clock::now();
  double last_t = -1;
  while (runner_.running()) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_seconds();
    const render::ToolState tool = draw(" | " + device_name);
    viewer_->render();
    times_.add(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
               thread_cpu_seconds() - c0);
    if (snap_.time > last_t) {  // frames at the session's times (the first may repeat t = 0)
      if (rec) {
        rec->add_surface(snap_.time, frame_.positions);
        rec->add_dots(snap_.time, frame_.dots, frame_.valid);
      }
      if (!a.frames.empty()) viewer_->save_frame(a.frames, f);
      if (!shot_done && snap_.time >= shot_time) {
        viewer_->screenshot(a.screenshot);
        shot_done = true;
      }
      last_t = snap_.time;
      ++f;
    }
    if (viewer_->force_warning() && !warned)
      std::cerr << "view: WARNING t = " << snap_.time << " s: force " << tool.force_N.norm()
                << " N above the safe limit " << a.safe_limit << " N\n";
    warned = viewer_->force_warning();
    ++drawn;
    std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(drawn) / a.fps));
  }
  if (!shot_done) viewer_->screenshot(a.screenshot);
  if (rec) rec->close();
  if (!a.screenshot.empty()) std::cout << "screenshot " << a.screenshot << "\n";
  if (!a.frames.empty()) std::cout << "frames " << a.frames << "/frame_*.png (" << f << ")\n";
  if (rec) std::cout << "session " << a.record << "\n";
}

// The c and f keys switch the loop itself.
void LiveView::apply_toggles() {
  const render::StylusToggles tg = ui_->stylus.toggles();
  if (tg.robust_collision != ui_->applied.robust_collision) {
    const auto mode = tg.robust_collision ? haptic::CollisionMode::robust : haptic::CollisionMode::paper;
    if (!runner_.set_collision(mode))
      std::cerr << "view: the model has no nodes for the paper's collision test\n";
    ui_->applied.robust_collision = tg.robust_collision;
  }
  if (tg.fem_force != ui_->applied.fem_force) {
    const auto source = tg.fem_force ? haptic::ForceSource::fem : haptic::ForceSource::roark;
    if (!runner_.set_force_source(source)) std::cerr << "view: the model has no Roark plate\n";
    ui_->applied.fem_force = tg.fem_force;
  }
}

// The v key starts and ends a recording at the frame rate.
void LiveView::record_toggle(const std::map<std::string, std::string>& meta) {
  const bool recording = ui_->stylus.toggles().recording;
  if (recording && !ui_->rec) {
    const std::string dir = options_.record.empty() ? "session-" + timestamp() : options_.record;
    ui_->rec.emplace(dir, frame_.rest, meta);
    std::cerr << "view: recording to " << dir << " (samples at the frame rate)\n";
  } else if (!recording && ui_->rec) {
    ui_->rec->close();
    std::cerr << "view: recorded " << ui_->recorded << " frames to " << ui_->rec->dir() << "\n";
    ui_->rec.reset();
    ui_->recorded = 0;
  }
}

bool LiveView::tick(const std::map<std::string, std::string>& meta) {
  if (!runner_.running()) return false;
  if (input_) input_->set_pose(ui_->stylus.position(), ui_->stylus.buttons());  // else a device drives it
  apply_toggles();
  if (ui_->stylus.toggles().paused) return true;  // the view (and the recording) hold; the session runs on
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  record_toggle(meta);
  std::optional<render::SessionRecorder>& rec = ui_->rec;
  const render::ToolState tool = draw(rec ? " | REC" : "");
  if (rec && snap_.time > 0) {
    try {
      rec->add_sample({snap_.time, tool.stylus, tool.proxy, tool.force_N, tool.contact});
      rec->add_surface(snap_.time, frame_.positions);
      rec->add_dots(snap_.time, frame_.dots, frame_.valid);
      ++ui_->recorded;
    } catch (const std::invalid_argument&) {  // the same tick twice (no new sample): skip
    }
  }
  times_.add(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
             thread_cpu_seconds() - c0);
  return true;
}

void LiveView::run_interactive(const std::map<std::string, std::string>& meta) {
  ui_ = std::make_unique<Interactive>(top_z_, beat_radius_);
  std::cerr << "view: " << render::InteractiveStylus::help() << "\n";
  viewer_->run(
      &ui_->stylus, [&] { return tick(meta); },
      [&](const std::string&, render::SessionKey k) {
        if (input_ && k == render::SessionKey::reset)
          input_->set_pose(ui_->stylus.position(), ui_->stylus.buttons());
      },
      1.0 / options_.fps);
  if (ui_->rec) ui_->rec->close();
  runner_.stop();
}

namespace {
// JSON has no NaN: a figure that could not be measured is null.
std::string json_number(double v) { return std::isfinite(v) ? std::to_string(v) : "null"; }
}  // namespace

void print_view_line(std::ostream& out, const FrameTimes& times, const SessionSummary& s) {
  const double p50 = percentile(times.wall_ms, 0.5), p99 = percentile(times.wall_ms, 0.99);
  const double cpu50 = percentile(times.cpu_ms, 0.5), cpu99 = percentile(times.cpu_ms, 0.99);
  out << "frames " << times.wall_ms.size() << ", frame ms p50 " << p50 << ", p99 " << p99
      << " (viewer CPU ms p50 " << cpu50 << ", p99 " << cpu99 << "); haptic " << s.timing.ticks_total
      << " ticks, " << s.timing.ticks_missed << " missed; " << s.solves << " FEM solves (" << s.solve_ms_mean
      << " ms mean); servo " << s.servo_cpu
      << (s.worker_fifo ? ", workers SCHED_FIFO" : ", workers not real time") << ", servo loop "
      << s.timing.scheduling << "\n";
}

void write_view_summary(const std::string& file, const FrameTimes& times, const ViewFrame& frame,
                        const mesh::TetMesh& mesh, const SessionSummary& s) {
  std::ofstream js(file);
  if (!js) throw std::runtime_error(file + ": cannot write");
  const double first = times.first_ms < 0 ? std::nan("") : times.first_ms;
  js << "{\n  \"frames\": " << times.wall_ms.size()
     << ",\n  \"frame_ms_p50\": " << json_number(percentile(times.wall_ms, 0.5))
     << ",\n  \"frame_ms_p99\": " << json_number(percentile(times.wall_ms, 0.99))
     << ",\n  \"frame_ms_max\": " << json_number(percentile(times.wall_ms, 1.0))
     << ",\n  \"first_frame_ms\": " << json_number(first)
     << ",\n  \"viewer_cpu_ms_p50\": " << json_number(percentile(times.cpu_ms, 0.5))
     << ",\n  \"viewer_cpu_ms_p99\": " << json_number(percentile(times.cpu_ms, 0.99))
     << ",\n  \"surface_vertices\": " << frame.rest.vertices.rows() << ",\n  \"tets\": " << mesh.tet_count()
     << ",\n  \"haptic_ticks\": " << s.timing.ticks_total
     << ",\n  \"haptic_ticks_missed\": " << s.timing.ticks_missed << ",\n  \"fem_solves\": " << s.solves
     << ",\n  \"fem_solve_ms_mean\": " << json_number(s.solve_ms_mean) << ",\n  \"servo_cpu\": \""
     << s.servo_cpu << "\",\n  \"servo_scheduling\": \"" << s.timing.scheduling
     << "\",\n  \"camera_frames\": " << s.frames << ",\n  \"duration_s\": " << json_number(s.duration)
     << "\n}\n";
}

}  // namespace beatsim::session
