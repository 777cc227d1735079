// beatsim view: a live training session on the FEM model, drawn by the VTK viewer. The session
// (session::SessionRunner: vision, FEM and 1 kHz servo threads) runs in the background; the viewer
// (session::LiveView) polls its snapshot at <= --fps. This file parses and calls: the stages come
// from apps/session/stages.hpp (as for beatsim session), the device from apps/session/devices.hpp.
#ifdef BEATSIM_WITH_VTK
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "apps/command.hpp"
#include "apps/session/devices.hpp"
#include "apps/session/live_view.hpp"
#include "apps/session/runner.hpp"
#include "apps/session/stages.hpp"
#include "apps/session/volume_output.hpp"
#include "mesh/scene.hpp"

namespace beatsim::app {
namespace {
namespace fs = std::filesystem;

struct ViewArgs {
  SceneArgs scene;
  std::string device;  // empty: interactive on screen, phantom-sim off screen
  std::string vision = "twin";
  session::LiveViewOptions live;  // offscreen, screenshot, frames, record, fps, duration, time, ...
  std::string summary, vtk;
  double vtk_rate = 10;  // Hz of session time, 0: every FEM refresh
  int contact_nodes = 6;
  bool no_realtime = false;
  // Servo spin before each deadline. 50 us, not session's 700, by the figures on the 104 820-tet
  // heart patch (10 s offscreen, two runs each, machine shared): missed ticks 8 / 20 at 50 us and
  // 6 / 18 at 700 us (no real gain), frame ms p99 39 / 35 against 63 / 67: the viewer thread and
  // llvmpipe are not pinned and run on the servo's CPU about half the time (ps -L psr samples).
  double spin_us = 50;
};

void check(const ViewArgs& a) {
  if (!(a.live.fps > 0 && a.live.fps <= 30))
    throw std::invalid_argument("--fps must lie in (0, 30] (frames per second)");
  if (!(a.live.duration > 0 && a.live.duration <= 3600))
    throw std::invalid_argument("--duration must lie in (0, 3600] s");
  if (!(a.live.safe_limit > 0)) throw std::invalid_argument("--safe-limit must be > 0 N");
  if (!a.live.offscreen && (!a.live.screenshot.empty() || !a.live.frames.empty()))
    throw std::invalid_argument("--screenshot and --frames need --offscreen");
}

// The top of the mesh under the centre: where the scripted hands press.
double top_under_centre(const mesh::TetMesh& mesh) {
  double top_z = -1e9, best = 1e18;
  for (int node : mesh.set("top")) {
    const double r = mesh.nodes.row(node).head<2>().norm();
    if (r < best) best = r, top_z = mesh.nodes(node, 2);
  }
  return top_z;
}

void run(const ViewArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
  check(a);
  const std::string device_name =
      a.device.empty() ? (a.live.offscreen ? "phantom-sim" : "interactive") : a.device;
  const session::DeviceChoice choice = session::parse_device(device_name, true);
  if (a.live.offscreen && choice.kind == session::DeviceKind::interactive)
    throw std::invalid_argument("--device interactive needs a window (drop --offscreen)");
  session::SessionStageOptions so;
  if (a.vision != "twin" && a.vision != "scripted")
    throw std::invalid_argument("--vision '" + a.vision + "': expected twin or scripted");
  so.vision = session::parse_vision(a.vision);
  so.contact_nodes = a.contact_nodes;
  // The model stage and its vision, wired once for `beatsim session` and this viewer.
  session::SessionStages stages = session::make_session_stages(scene, so, &std::cerr);
  if (stages.fem == nullptr) throw std::logic_error("view: the session's model stage has no FEM mesh");
  const mesh::TetMesh& mesh = stages.fem->model().mesh();
  std::unique_ptr<render::VolumeRecorder> volume;  // declared after the stage: closed before it goes
  if (!a.vtk.empty()) volume = session::attach_volume_recorder(stages, a.vtk, a.vtk_rate);
  const double top_z = top_under_centre(mesh);
  std::cerr << "view: " << scene.name << ", " << mesh.tet_count() << " tets, " << mesh.node_count()
            << " nodes\n";
  const session::SessionDevice device =
      session::make_device(choice, scene.rates.haptic, a.live.duration, top_z);
  // Off screen for --duration; on screen (duration 0) until q.
  session::SessionConfig cfg =
      session::session_config(scene, a.live.offscreen ? a.live.duration : 0, !a.no_realtime, a.spin_us);
  const std::map<std::string, std::string> meta{{"scene", scene.name},
                                                {"safe_force_N", std::to_string(a.live.safe_limit)},
                                                {"device", device_name},
                                                {"model", stages.model->name()},
                                                {"force_model", "FEM (Norton local model, 1 kHz)"}};
  // Off screen, a recording's samples are the servo loop's own 1 kHz per-tick log.
  if (a.live.offscreen && !a.live.record.empty()) {
    fs::create_directories(a.live.record);
    cfg.log = fs::path(a.live.record) / "session.csv";
  }
  session::SessionRunner runner(*device.device, *stages.model, cfg, stages.frames.get(), &std::cerr);
  if (device.input) device.input->set_pose(Eigen::Vector3d(0, 0, top_z + 10));
  runner.start();
  const bool membrane = scene.kind == mesh::SceneKind::membrane;
  const double beat_radius =
      membrane ? scene.membrane.radius : std::min(scene.heart.length, scene.heart.width) / 2;
  session::LiveView view(runner, mesh, scene, a.live, device.input, top_z, beat_radius);
  std::cerr << "view: " << device.device->name() << " on " << stages.model->name()
            << "; vision: " << (stages.frames ? stages.frames->name() : std::string("none (scripted beat)"))
            << "; surface " << view.frame().rest.vertices.rows() << " vertices, "
            << view.frame().rest.triangles.rows() << " triangles\n";
  if (a.live.offscreen)
    view.run_offscreen(meta, device_name);
  else
    view.run_interactive(meta);
  const session::SessionSummary s = runner.wait();
  if (volume) {
    volume->close();
    std::cout << "volume " << volume->pvd_file().string() << ": " << volume->written() << " steps ("
              << volume->dropped() << " dropped: writer behind)\n";
  }
  session::print_view_line(std::cout, view.times(), s);
  if (!a.summary.empty()) session::write_view_summary(a.summary, view.times(), view.frame(), mesh, s);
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
  cmd->add_flag("--offscreen", args->live.offscreen, "Render without a window (a device drives the stylus)");
  cmd->add_option("--screenshot", args->live.screenshot, "PNG of the frame at --time (off screen)");
  cmd->add_option("--frames", args->live.frames,
                  "Directory for a PNG sequence frame_000000.png ... (off screen)");
  cmd->add_option("--record", args->live.record, "Session directory to record (see beatsim replay/report)");
  cmd->add_option("--summary", args->summary, "JSON of the frame times and session rates");
  cmd->add_option("--vtk", args->vtk,
                  "Directory for the FEM volume series: volume.pvd (open in ParaView) + volume_%05d.vtu");
  cmd->add_option("--vtk-rate", args->vtk_rate,
                  "Volume steps per session second at most (0: every refresh), Hz")
      ->capture_default_str();
  cmd->add_option("--duration", args->live.duration, "Off-screen session length, s")->capture_default_str();
  cmd->add_option("--fps", args->live.fps, "Viewer frames per second, at most 30")->capture_default_str();
  cmd->add_option("--time", args->live.time, "Session time of the --screenshot, s (default: mid session)");
  cmd->add_option("--safe-limit", args->live.safe_limit, "Safe force on tissue, N (warning above)")
      ->capture_default_str();
  cmd->add_option("--contact-nodes", args->contact_nodes, "Nodes of the haptic local model, 1..12")
      ->capture_default_str();
  cmd->add_flag("--no-realtime", args->no_realtime, "Do not ask for SCHED_FIFO");
  cmd->add_option("--spin-us", args->spin_us, "Servo loop: spin this long before each deadline, us (< 1000)")
      ->capture_default_str();
  cmd->add_option("--width", args->live.width, "Window width, pixels")->capture_default_str();
  cmd->add_option("--height", args->live.height, "Window height, pixels")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
#endif  // BEATSIM_WITH_VTK
