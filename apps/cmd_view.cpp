// beatsim view: a live training session on the FEM model, drawn by the VTK viewer. The session
// (session::SessionRunner: vision, FEM and 1 kHz servo threads) runs in the background; the viewer
// polls its snapshot at <= --fps and updates the surface in place. apps/ only wires: the stages
// come from apps/session/stages.hpp (as for beatsim session), the devices are haptic's, the scene
// render's.
#ifdef BEATSIM_WITH_VTK
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "apps/command.hpp"
#include "apps/session/fem_stage.hpp"
#include "apps/session/runner.hpp"
#include "apps/session/stages.hpp"
#include "apps/session/view_frame.hpp"
#include "apps/session/volume_output.hpp"
#include "fem/roark.hpp"
#include "haptic/input_device.hpp"
#include "haptic/scripted_device.hpp"
#include "haptic/simulated_phantom.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "render/interactive_stylus.hpp"
#include "render/session.hpp"
#include "render/viewer.hpp"

namespace beatsim::app {
namespace {
namespace fs = std::filesystem;

struct ViewArgs {
  SceneArgs scene;
  std::string device;  // empty: interactive on screen, phantom-sim off screen
  std::string vision = "twin";
  bool offscreen = false;
  std::string screenshot, frames, record, summary, vtk;
  double vtk_rate = 10;  // Hz of session time, 0: every FEM refresh
  double duration = 4.0;
  double fps = 30.0;
  double time = -1;
  double safe_limit = 1.5;
  int contact_nodes = 6;
  bool no_realtime = false;
  // Servo spin before each deadline. 50 us, not session's 700, by the figures on the 104 820-tet
  // heart patch (10 s offscreen, two runs each, machine shared): missed ticks 8 / 20 at 50 us and
  // 6 / 18 at 700 us (no real gain), frame ms p99 39 / 35 against 63 / 67: the viewer thread and
  // llvmpipe are not pinned and run on the servo's CPU about half the time (ps -L psr samples).
  double spin_us = 50;
  int width = 1024, height = 768;
};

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

// JSON has no NaN: a figure that could not be measured is null.
std::string json_number(double v) { return std::isfinite(v) ? std::to_string(v) : "null"; }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

struct FrameTimer {
  std::vector<double> wall_ms, cpu_ms;
  double first_ms = std::nan("");  // the first frame compiles the shaders: reported apart
  void add(double wall_s, double cpu_s) {
    if (std::isnan(first_ms)) {
      first_ms = 1e3 * wall_s;
      return;
    }
    wall_ms.push_back(1e3 * wall_s);
    cpu_ms.push_back(1e3 * cpu_s);
  }
};

void run(const ViewArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
  if (!(a.fps > 0 && a.fps <= 30))
    throw std::invalid_argument("--fps must lie in (0, 30] (frames per second)");
  if (!(a.duration > 0 && a.duration <= 3600))
    throw std::invalid_argument("--duration must lie in (0, 3600] s");
  if (!(a.safe_limit > 0)) throw std::invalid_argument("--safe-limit must be > 0 N");
  if (!a.offscreen && (!a.screenshot.empty() || !a.frames.empty()))
    throw std::invalid_argument("--screenshot and --frames need --offscreen");
  const std::string device_name = a.device.empty() ? (a.offscreen ? "phantom-sim" : "interactive") : a.device;
  if (device_name != "interactive" && device_name != "phantom-sim" && device_name.rfind("scripted:", 0) != 0)
    throw std::invalid_argument("--device '" + device_name +
                                "': expected interactive, phantom-sim or scripted:FILE");
  if (a.offscreen && device_name == "interactive")
    throw std::invalid_argument("--device interactive needs a window (drop --offscreen)");

  if (a.vision != "twin" && a.vision != "scripted")
    throw std::invalid_argument("--vision '" + a.vision + "': expected twin or scripted");

  // The model stage and its vision, wired once for `beatsim session` and this viewer
  // (apps/session/stages.hpp): the twin's stereo frames tracked at the camera rate drive the FEM
  // (membrane: dot tracker, clamp held; heart patch: SSD tracker, base held), or with --vision
  // scripted the membrane's clamp moved by the scripted beat.
  session::SessionStageOptions so;
  so.vision = a.vision;
  so.contact_nodes = a.contact_nodes;
  session::SessionStages stages = session::make_session_stages(scene, so, &std::cerr);
  const mesh::TetMesh* model_mesh = nullptr;
  if (const auto* v = dynamic_cast<const session::FemVisionStage*>(stages.model.get()))
    model_mesh = &v->solver().model().mesh();
  else if (const auto* f = dynamic_cast<const session::FemMembraneStage*>(stages.model.get()))
    model_mesh = &f->model().mesh();
  if (model_mesh == nullptr) throw std::logic_error("view: the session's model stage has no FEM mesh");
  const mesh::TetMesh& mesh = *model_mesh;
  session::ModelStage* stage = stages.model.get();
  std::unique_ptr<render::VolumeRecorder> volume;  // declared after the stage: closed before it goes
  if (!a.vtk.empty()) volume = session::attach_volume_recorder(*stage, a.vtk, a.vtk_rate);
  const session::FrameSource* frames = stages.frames.get();
  const bool membrane = scene.kind == mesh::SceneKind::membrane;
  const double beat_radius =
      membrane ? scene.membrane.radius : std::min(scene.heart.length, scene.heart.width) / 2;
  double top_z = -1e9;  // the top under the centre: where the scripted hands press
  {
    double best = 1e18;
    for (int node : mesh.set("top")) {
      const double r = mesh.nodes.row(node).head<2>().norm();
      if (r < best) best = r, top_z = mesh.nodes(node, 2);
    }
  }
  std::cerr << "view: " << scene.name << ", " << mesh.tet_count() << " tets, " << mesh.node_count()
            << " nodes\n";

  const double period = 1 / scene.rates.haptic;
  std::unique_ptr<haptic::Device> device;
  haptic::InputDevice* input = nullptr;
  if (device_name == "interactive") {
    auto d =
        std::make_unique<haptic::InputDevice>(period, haptic::phantom_premium_15a_limits(), "interactive");
    input = d.get();
    device = std::move(d);
  } else if (device_name == "phantom-sim") {
    const haptic::Trajectory press = session::press_cycle(4, 3);
    device = std::make_unique<haptic::SimulatedPhantom>(
        [press, top_z](double t) { return Eigen::Vector3d(press(t) + Eigen::Vector3d(0, 0, top_z)); },
        period);
  } else if (device_name.rfind("scripted:", 0) == 0) {
    device = std::make_unique<haptic::ScriptedDevice>(
        haptic::load_trajectory_csv(device_name.substr(9)), period, haptic::phantom_premium_15a_limits(),
        static_cast<std::size_t>(a.duration * scene.rates.haptic) + 16);
  } else {
    throw std::invalid_argument("--device '" + device_name +
                                "': expected interactive, phantom-sim or scripted:FILE");
  }

  // Off screen for --duration; on screen (duration 0) until q.
  session::SessionConfig cfg =
      session::session_config(scene, a.offscreen ? a.duration : 0, !a.no_realtime, a.spin_us);
  const std::map<std::string, std::string> meta{{"scene", scene.name},
                                                {"safe_force_N", std::to_string(a.safe_limit)},
                                                {"device", device_name},
                                                {"model", stage->name()},
                                                {"force_model", "FEM (Norton local model, 1 kHz)"}};
  // Off screen, a recording's samples are the servo loop's own 1 kHz per-tick log.
  if (a.offscreen && !a.record.empty()) {
    fs::create_directories(a.record);
    cfg.log = fs::path(a.record) / "session.csv";
  }
  session::SessionRunner runner(*device, *stage, cfg, stages.frames.get(), &std::cerr);
  if (input) input->set_pose(Eigen::Vector3d(0, 0, top_z + 10));
  runner.start();
  session::SessionSnapshot snap;
  while (!runner.snapshot(snap) || snap.surface.empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  session::ViewFrame frame(mesh, snap, scene);
  std::cerr << "view: " << device->name() << " on " << stage->name()
            << "; vision: " << (frames ? frames->name() : std::string("none (scripted beat)")) << "; surface "
            << frame.rest.vertices.rows() << " vertices, " << frame.rest.triangles.rows() << " triangles\n";

  render::ViewerOptions opt;
  opt.offscreen = a.offscreen;
  opt.width = a.width;
  opt.height = a.height;
  opt.safe_force_N = a.safe_limit;
  opt.scalar_lo = 0;
  opt.scalar_hi = 3;  // mm: fixed colours across a session and a movie
  opt.title = "beatsim view: " + scene.name;
  render::Viewer viewer(frame.rest, opt);
  FrameTimer timer;
  const fs::path summary_file = a.summary;

  // One frame: snapshot -> viewer; returns the tool drawn (its force is what is recorded).
  // The tool and the HUD show what the loop did (the keys switch the loop itself).
  auto draw = [&](const std::string& extra) {
    runner.snapshot(snap);
    const render::ToolState tool = frame.update(snap, false, false);
    viewer.set_surface(frame.positions, frame.magnitude);
    viewer.set_dots(frame.dots, frame.valid);
    viewer.set_tool(tool);
    std::string status = "t " + std::to_string(snap.time).substr(0, 5) + " s | " +
                         session::loop_mode_text(snap, scene) + (snap.watchdog ? " | WATCHDOG" : "") + extra;
    viewer.set_hud({snap.vision_fps, snap.fem_hz, snap.haptic_hz, status});
    return tool;
  };

  if (a.offscreen) {
    std::optional<render::SessionRecorder> rec;
    if (!a.record.empty())
      rec.emplace(a.record, frame.rest, meta, render::SessionRecorder::Samples::external);
    const double shot_time = a.time >= 0 ? a.time : a.duration / 2;
    bool shot_done = a.screenshot.empty(), warned = false;
    int f = 0;       // frames written (distinct session times)
    long drawn = 0;  // frames drawn, for the pacing
    const auto start = std::chrono::steady_clock::now();
    double last_t = -1;
    while (runner.running()) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_seconds();
      const render::ToolState tool = draw(" | " + device_name);
      viewer.render();
      timer.add(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                thread_cpu_seconds() - c0);
      if (snap.time > last_t) {  // frames at the session's times (the first may repeat t = 0)
        if (rec) {
          rec->add_surface(snap.time, frame.positions);
          rec->add_dots(snap.time, frame.dots, frame.valid);
        }
        if (!a.frames.empty()) viewer.save_frame(a.frames, f);
        if (!shot_done && snap.time >= shot_time) {
          viewer.screenshot(a.screenshot);
          shot_done = true;
        }
        last_t = snap.time;
        ++f;
      }
      if (viewer.force_warning() && !warned)
        std::cerr << "view: WARNING t = " << snap.time << " s: force " << tool.force_N.norm()
                  << " N above the safe limit " << a.safe_limit << " N\n";
      warned = viewer.force_warning();
      ++drawn;
      std::this_thread::sleep_until(start +
                                    std::chrono::duration<double>(static_cast<double>(drawn) / a.fps));
    }
    if (!shot_done) viewer.screenshot(a.screenshot);
    if (rec) rec->close();
    if (!a.screenshot.empty()) std::cout << "screenshot " << a.screenshot << "\n";
    if (!a.frames.empty()) std::cout << "frames " << a.frames << "/frame_*.png (" << f << ")\n";
    if (rec) std::cout << "session " << a.record << "\n";
  } else {
    render::InteractiveStylus stylus({0, 0, top_z + 10}, 0.5, {beat_radius + 10, beat_radius + 10, 40});
    std::optional<render::SessionRecorder> rec;
    int recorded = 0;
    render::StylusToggles applied;  // the modes handed to the loop (c and f switch them)
    auto tick = [&]() {
      if (!runner.running()) return false;
      if (input) input->set_pose(stylus.position(), stylus.buttons());  // else a device drives it
      const render::StylusToggles tg = stylus.toggles();
      if (tg.robust_collision != applied.robust_collision) {
        const auto mode = tg.robust_collision ? haptic::CollisionMode::robust : haptic::CollisionMode::paper;
        if (!runner.set_collision(mode))
          std::cerr << "view: the model has no nodes for the paper's collision test\n";
        applied.robust_collision = tg.robust_collision;
      }
      if (tg.fem_force != applied.fem_force) {
        const auto source = tg.fem_force ? haptic::ForceSource::fem : haptic::ForceSource::roark;
        if (!runner.set_force_source(source)) std::cerr << "view: the model has no Roark plate\n";
        applied.fem_force = tg.fem_force;
      }
      if (tg.paused) return true;  // the view (and the recording) hold; the session runs on
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_seconds();
      if (tg.recording && !rec) {
        const std::string dir = a.record.empty() ? "session-" + timestamp() : a.record;
        rec.emplace(dir, frame.rest, meta);
        std::cerr << "view: recording to " << dir << " (samples at the frame rate)\n";
      } else if (!tg.recording && rec) {
        rec->close();
        std::cerr << "view: recorded " << recorded << " frames to " << rec->dir() << "\n";
        rec.reset();
        recorded = 0;
      }
      const render::ToolState tool = draw(rec ? " | REC" : "");
      if (rec && snap.time > 0) {
        try {
          rec->add_sample({snap.time, tool.stylus, tool.proxy, tool.force_N, tool.contact});
          rec->add_surface(snap.time, frame.positions);
          rec->add_dots(snap.time, frame.dots, frame.valid);
          ++recorded;
        } catch (const std::invalid_argument&) {  // the same tick twice (no new sample): skip
        }
      }
      timer.add(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                thread_cpu_seconds() - c0);
      return true;
    };
    std::cerr << "view: " << render::InteractiveStylus::help() << "\n";
    viewer.run(
        &stylus, tick,
        [&](const std::string&, render::SessionKey k) {
          if (input && k == render::SessionKey::reset) input->set_pose(stylus.position(), stylus.buttons());
        },
        1.0 / a.fps);
    if (rec) rec->close();
    runner.stop();
  }
  const session::SessionSummary s = runner.wait();
  if (volume) {
    volume->close();
    std::cout << "volume " << volume->pvd_file().string() << ": " << volume->written() << " steps ("
              << volume->dropped() << " dropped: writer behind)\n";
  }
  // Frame figures: the viewer thread's update + render + glFinish (wall), and its CPU time (the
  // GL driver's own threads, llvmpipe under Xvfb, are not in it).
  const double p50 = percentile(timer.wall_ms, 0.5), p99 = percentile(timer.wall_ms, 0.99);
  const double cpu50 = percentile(timer.cpu_ms, 0.5), cpu99 = percentile(timer.cpu_ms, 0.99);
  std::cout << "frames " << timer.wall_ms.size() << ", frame ms p50 " << p50 << ", p99 " << p99
            << " (viewer CPU ms p50 " << cpu50 << ", p99 " << cpu99 << "); haptic " << s.timing.ticks_total
            << " ticks, " << s.timing.ticks_missed << " missed; " << s.solves << " FEM solves ("
            << s.solve_ms_mean << " ms mean); servo " << s.servo_cpu
            << (s.worker_fifo ? ", workers SCHED_FIFO" : ", workers not real time") << ", servo loop "
            << s.timing.scheduling << "\n";
  if (!summary_file.empty()) {
    std::ofstream js(summary_file);
    if (!js) throw std::runtime_error(summary_file.string() + ": cannot write");
    js << "{\n  \"frames\": " << timer.wall_ms.size() << ",\n  \"frame_ms_p50\": " << json_number(p50)
       << ",\n  \"frame_ms_p99\": " << json_number(p99)
       << ",\n  \"frame_ms_max\": " << json_number(percentile(timer.wall_ms, 1.0))
       << ",\n  \"first_frame_ms\": " << json_number(timer.first_ms)
       << ",\n  \"viewer_cpu_ms_p50\": " << json_number(cpu50)
       << ",\n  \"viewer_cpu_ms_p99\": " << json_number(cpu99)
       << ",\n  \"surface_vertices\": " << frame.rest.vertices.rows() << ",\n  \"tets\": " << mesh.tet_count()
       << ",\n  \"haptic_ticks\": " << s.timing.ticks_total
       << ",\n  \"haptic_ticks_missed\": " << s.timing.ticks_missed << ",\n  \"fem_solves\": " << s.solves
       << ",\n  \"fem_solve_ms_mean\": " << json_number(s.solve_ms_mean) << ",\n  \"servo_cpu\": \""
       << s.servo_cpu << "\",\n  \"servo_scheduling\": \"" << s.timing.scheduling
       << "\",\n  \"camera_frames\": " << s.frames << ",\n  \"duration_s\": " << json_number(s.duration)
       << "\n}\n";
  }
}

const Command command(60, [](CLI::App& root) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = root.add_subcommand(
      "view",
      "A live training session on the FEM model, drawn by VTK. The session runs in the background\n"
      "(as `beatsim session`): the digital twin's beating tissue seen by the stereo rig and tracked at\n"
      "the camera rate (membrane: dots, clamp held; heart patch: SSD, base held) drives the FEM\n"
      "(apps/session/fem_stage.hpp), whose local model the 1 kHz haptic loop renders; --vision scripted "
      "skips\n"
      "the twin and moves the membrane's clamp by a scripted beat (membrane only). The FEM surface\n"
      "is redrawn in place at <= --fps, coloured by displacement magnitude (mm) with a scalar bar; tracked "
      "dots\n"
      "(white; red = lost), the stylus, its proxy and the force (N) as an arrow; the heads-up line\n"
      "shows the measured vision fps, FEM Hz, haptic Hz and the force; a warning above --safe-limit.\n"
      "On screen the stylus is yours (--device interactive): arrows, a/z and Ctrl+drag move it;\n"
      "space pauses the view, r resets the stylus, c switches the haptic loop between the robust proxy\n"
      "and the paper's collision test (3 nearest of the 47 nodes), f between the FEM force and the\n"
      "Roark oracle (eq. 4.1 at the contact point; the heart patch: a clamped-disc stand-in); the\n"
      "force cross-fades over 50 ms and the HUD names what you feel; v records a session (see\n"
      "beatsim replay/report), q quits. Off screen (under xvfb-run) a device drives it for --duration\n"
      "s: phantom-sim (a simulated PHANToM pressing every 4 s) or scripted:FILE (CSV t_s,x_mm,y_mm,z_mm);\n"
      "--screenshot, PNG --frames, --record (the loop's 1 kHz log, surface and dot series), --summary\n"
      "(frame ms p50/p99 and session figures, JSON). The twin renders its frames first (~10 s).\n"
      "Example: xvfb-run -a beatsim view --scene heart_patch --offscreen --screenshot view.png\n" +
          std::string(session::volume_output_help()));
  add_scene_options(*cmd, args->scene);
  cmd->add_option("--device", args->device,
                  "interactive (default on screen), phantom-sim (default off screen) or scripted:FILE");
  cmd->add_option("--vision", args->vision,
                  "twin: the digital twin's beating tissue, tracked (dots / SSD), drives the FEM; scripted: "
                  "the membrane's clamp moved by a scripted beat, no vision (fast start)")
      ->capture_default_str();
  cmd->add_flag("--offscreen", args->offscreen, "Render without a window (a device drives the stylus)");
  cmd->add_option("--screenshot", args->screenshot, "PNG of the frame at --time (off screen)");
  cmd->add_option("--frames", args->frames, "Directory for a PNG sequence frame_000000.png ... (off screen)");
  cmd->add_option("--record", args->record, "Session directory to record (see beatsim replay/report)");
  cmd->add_option("--summary", args->summary, "JSON of the frame times and session rates");
  cmd->add_option("--vtk", args->vtk,
                  "Directory for the FEM volume series: volume.pvd (open in ParaView) + volume_%05d.vtu");
  cmd->add_option("--vtk-rate", args->vtk_rate,
                  "Volume steps per session second at most (0: every refresh), Hz")
      ->capture_default_str();
  cmd->add_option("--duration", args->duration, "Off-screen session length, s")->capture_default_str();
  cmd->add_option("--fps", args->fps, "Viewer frames per second, at most 30")->capture_default_str();
  cmd->add_option("--time", args->time, "Session time of the --screenshot, s (default: mid session)");
  cmd->add_option("--safe-limit", args->safe_limit, "Safe force on tissue, N (warning above)")
      ->capture_default_str();
  cmd->add_option("--contact-nodes", args->contact_nodes, "Nodes of the haptic local model, 1..12")
      ->capture_default_str();
  cmd->add_flag("--no-realtime", args->no_realtime, "Do not ask for SCHED_FIFO");
  cmd->add_option("--spin-us", args->spin_us, "Servo loop: spin this long before each deadline, us (< 1000)")
      ->capture_default_str();
  cmd->add_option("--width", args->width, "Window width, pixels")->capture_default_str();
  cmd->add_option("--height", args->height, "Window height, pixels")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
#endif  // BEATSIM_WITH_VTK
