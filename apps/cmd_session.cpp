// beatsim session: vision, model and the 1 kHz haptic loop together, headless, with a per-tick
// log and a timing summary.
#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "apps/session/devices.hpp"
#include "apps/session/runner.hpp"
#include "apps/session/session.hpp"
#include "apps/session/stages.hpp"
#include "haptic/modes.hpp"
#include "mesh/scene.hpp"
#ifdef BEATSIM_WITH_VTK
#include "apps/session/volume_output.hpp"
#endif

namespace beatsim::app {
namespace {

struct SessionArgs {
  SceneArgs scene;
  std::string device = "phantom-sim";
  double duration = 10;
  std::string log;
  std::string summary;
  double coupling = 3.0;
  std::string dropout;
  bool no_realtime = false;
  std::string model = "fem";
  std::string collision = "robust";
  std::string force = "fem";
  // 0.7 ms of each 1 ms period: this kernel is PREEMPT_NONE, so another process inside a system
  // call on the servo CPU delays a sleeping SCHED_FIFO thread's wake-up by up to ms; spinning keeps
  // the CPU (measured under build load: 99.9 % on time at 700 us against 98.6 % at 50 us) while
  // staying below the kernel's 95 % real-time budget.
  double spin_us = 700;
  std::string vision = "twin";
  session::SessionStageOptions stage;  // contact nodes, recorded frames, rig, twin (vision/model: above)
  bool no_pin = false;
  bool no_probe = false;
  std::string vtk;       // volume output directory
  double vtk_rate = 10;  // Hz of session time, 0: every FEM refresh
};

// The heart patch's simulated hand presses the dome near its top (z = dome height at rest there).
double press_height(const mesh::Scene& scene) {
  if (scene.kind != mesh::SceneKind::heart_patch) return 0.0;
  return scene.heart.dome_height * (1 - (16.0 / (0.25 * scene.heart.length * scene.heart.length) +
                                         9.0 / (0.25 * scene.heart.width * scene.heart.width)));
}

session::SessionStageOptions stage_options(const SessionArgs& args) {
  session::SessionStageOptions so = args.stage;
  so.vision = session::parse_vision(args.vision);
  so.model = session::parse_model(args.model);
  return so;
}

session::SessionConfig config_of(const SessionArgs& args, const mesh::Scene& scene) {
  session::SessionConfig cfg = session::session_config(scene, args.duration, !args.no_realtime, args.spin_us);
  cfg.pin_cpus = !args.no_pin;
  cfg.stall_probe = !args.no_probe;
  cfg.pipeline.render.coupling_stiffness = args.coupling;
  cfg.pipeline.collision = haptic::parse_collision(args.collision);
  cfg.pipeline.force_source = haptic::parse_force_source(args.force);
  cfg.log = args.log;
  if (!args.dropout.empty()) {
    const auto colon = args.dropout.find(':');
    if (colon == std::string::npos)
      throw std::invalid_argument("--vision-dropout '" + args.dropout + "': expected START:LENGTH in s");
    cfg.dropout_start = parse_range(args.dropout.substr(0, colon), "--vision-dropout")[0];
    cfg.dropout_length = parse_range(args.dropout.substr(colon + 1), "--vision-dropout")[0];
    if (!(cfg.dropout_length > 0))
      throw std::invalid_argument("--vision-dropout '" + args.dropout + "': LENGTH must be > 0");
  }
  return cfg;
}

void run(const SessionArgs& args) {
  const mesh::Scene scene = mesh::load_scene(args.scene.scene, args.scene.overrides);
  // Every mode is parsed and checked before the device is built or anything is meshed.
  const session::SessionStageOptions so = stage_options(args);
  session::check_stage_options(scene, so);
  const session::SessionConfig cfg = config_of(args, scene);
  if (cfg.pipeline.force_source == haptic::ForceSource::roark && so.vision == session::VisionKind::scripted &&
      so.model == session::ModelKind::synthetic)
    throw std::invalid_argument("--force roark: the synthetic model has no Roark plate (use --model fem)");
  const session::SessionDevice device = session::make_device(
      session::parse_device(args.device, false), scene.rates.haptic, args.duration, press_height(scene));
  session::SessionStages stages = session::make_session_stages(scene, so, &std::cerr);
#ifdef BEATSIM_WITH_VTK
  std::unique_ptr<render::VolumeRecorder> volume;  // closed before the stage goes
  if (!args.vtk.empty()) volume = session::attach_volume_recorder(stages, args.vtk, args.vtk_rate);
#else
  if (!args.vtk.empty()) throw std::invalid_argument("--vtk " + args.vtk + ": beatsim was built without VTK");
#endif
  std::cerr << "session: " << device.device->name() << ", model: " << stages.model->name() << "; vision: "
            << (stages.frames ? stages.frames->name()
                              : "scripted motion (no tracking): the clamp moves by a scripted beat")
            << ", " << cfg.camera_rate << " Hz; collision " << args.collision << ", force "
            << (cfg.pipeline.force_source == haptic::ForceSource::roark ? session::roark_plate_of(scene).label
                                                                        : std::string("fem (local model)"))
            << "\n";
  const session::SessionSummary s =
      session::run_session(*device.device, *stages.model, cfg, &std::cerr, stages.frames.get());
  if (!args.summary.empty()) session::write_summary_json(s, args.summary);
#ifdef BEATSIM_WITH_VTK
  if (volume) {
    volume->close();
    std::cout << "volume " << volume->pvd_file().string() << ": " << volume->written() << " steps ("
              << volume->dropped() << " dropped: writer behind)\n";
  }
#endif
  session::print_summary(s, cfg.fem_rate, std::cout, std::cerr);
}

void add_options(CLI::App& cmd, SessionArgs& args) {
  add_scene_options(cmd, args.scene);
  cmd.add_option("--device", args.device, "phantom-sim or scripted:FILE")->capture_default_str();
  cmd.add_option("--duration", args.duration, "Session length, s")->capture_default_str();
  cmd.add_option("--log", args.log, "Per-tick CSV output file");
  cmd.add_option("--summary", args.summary, "Timing summary JSON output file");
  cmd.add_option("--coupling", args.coupling,
                 "Virtual coupling stiffness, N/mm (clamped to the device's stable stiffness)")
      ->capture_default_str();
  cmd.add_option("--vision-dropout", args.dropout,
                 "START:LENGTH (s): flag tracked frames invalid over that window (exercises the "
                 "watchdog; the last good model stays in force)");
  cmd.add_flag("--no-realtime", args.no_realtime, "Do not ask for SCHED_FIFO");
  cmd.add_flag("--no-pin", args.no_pin, "Do not pin the servo thread to its own CPU");
  cmd.add_flag("--no-stall-probe", args.no_probe,
               "Do not run the idle spinner that tells CPU stalls from the loop's own lateness");
  cmd.add_option("--vision", args.vision, "twin, recorded (--left/--right or --stereo-video) or scripted")
      ->capture_default_str();
  cmd.add_option("--left", args.stage.left, "Recorded left images: printf pattern, glob or video");
  cmd.add_option("--right", args.stage.right, "Recorded right images, the same way");
  cmd.add_option("--stereo-video", args.stage.stereo_video, "One side-by-side stereo video (left | right)");
  cmd.add_option("--rig", args.stage.rig, "Rig file (default: the scene's rig)");
  cmd.add_option("--twin-frames", args.stage.twin_frames,
                 "Twin: frames per beat (beat = camera rate / frames)")
      ->capture_default_str();
  cmd.add_option("--beat-amplitude", args.stage.beat_amplitude, "Twin: peak bulge of the membrane, mm")
      ->capture_default_str();
  cmd.add_option("--supersample", args.stage.supersample, "Twin: anti-aliasing samples per pixel side")
      ->capture_default_str();
  cmd.add_option("--model", args.model,
                 "fem: the scene's tet mesh and FemModel (fem/); synthetic: a Roark-scaled cotangent "
                 "membrane (fast stand-in)")
      ->capture_default_str();
  cmd.add_option("--spin-us", args.spin_us,
                 "Busy-wait this long before each deadline instead of sleeping: the servo thread keeps "
                 "its CPU, so other processes' system calls cannot delay its wake-up (costs that much of "
                 "one CPU; 50 frees it at the price of late ticks under load), us")
      ->capture_default_str();
  cmd.add_option("--collision", args.collision, "Collision test: robust or paper")->capture_default_str();
  cmd.add_option("--force", args.force, "Force law: fem or roark (eq. 4.1)")->capture_default_str();
  cmd.add_option("--contact-nodes", args.stage.contact_nodes, "Nodes of the local model, 1..12")
      ->capture_default_str();
  cmd.add_option("--vtk", args.vtk,
                 "Directory for the FEM volume series: volume.pvd (open in ParaView) + volume_%05d.vtu");
  cmd.add_option("--vtk-rate", args.vtk_rate,
                 "Volume steps per session second at most (0: every refresh), Hz")
      ->capture_default_str();
}

const Command command(60, [](CLI::App& root) {
  auto args = std::make_shared<SessionArgs>();
  CLI::App* cmd = root.add_subcommand(
      "session",
      "Run vision, the model at the FEM rate and the haptic loop at 1 kHz together, headless.\n"
      "Threads: vision at the camera rate, model at the FEM rate (Norton-equivalent local model of the\n"
      "contact nodes), haptics at the scene's haptic rate with SCHED_FIFO when permitted. Writes a\n"
      "per-tick CSV (time, stylus, proxy, contact, force N, model age s, timing) and a JSON summary\n"
      "(ticks_total, ticks_late: > 0.2 ms off deadline, ticks_missed: period > 2 ms, compute_us_p50,\n"
      "compute_us_p999, force_max_N, collision, force_source).\n"
      "--collision robust (default: god-object proxy on the surface) or paper (section 4.2: the 3 of the\n"
      "47 nodes nearest the stylus, angle sum 2 pi +- 0.05 rad, force interpolated from the nodes);\n"
      "--force fem (default: the local FEM model) or roark (paper eq. 4.1 at the contact point, N/mm;\n"
      "the heart patch uses a clamped disc of its half-width as a stand-in). The log's collision and\n"
      "force_source columns say what each tick ran.\n"
      "Vision (--vision): twin (default): the digital twin pre-renders one beat of the membrane bulging\n"
      "(--twin-frames at the camera rate, ~0.1 s per pair, progress on stderr), then the real dot tracker +\n"
      "triangulation runs on it at the camera rate; recorded: the same tracker on --left/--right or\n"
      "--stereo-video frames (as `beatsim track` reads them), looped; the tracked dots drive the FEM as\n"
      "Dirichlet conditions (superposition), flagged frames keep the last good model. scripted: no\n"
      "tracking, the clamp moves by a scripted beat (1.2 Hz, 1.5 mm lift, 1 mm tilt), with --model fem\n"
      "(FemModel) or synthetic (a fast stand-in).\n"
      "--scene heart_patch: the twin's beating heart (one beat looped, no respiration), the SSD tracker on\n"
      "the scene's grid of tracked points, the FEM with its base held and those points driven.\n"
      "Devices: phantom-sim (simulated PHANToM 1.5A, a hand pressing and sliding every 4 s) or\n"
      "scripted:FILE (CSV t_s,x_mm,y_mm,z_mm).\n"
      "The local stiffness is cached per contact-node set, so a refresh is one solve once the sets\n"
      "around the stylus were seen. The servo thread is pinned to its own CPU (--no-pin: not) with an\n"
      "idle spinner beside it; the summary's missed_note says what took the CPU when ticks were late.\n"
      "Example: beatsim session --scene membrane --device phantom-sim --duration 60 --log ticks.csv "
      "--summary summary.json --vtk out/volume\n"
#ifdef BEATSIM_WITH_VTK
          + std::string(session::volume_output_help())
#endif
  );
  add_options(*cmd, *args);
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
