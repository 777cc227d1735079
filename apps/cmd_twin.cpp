// beatsim twin: the digital twin writes stereo image sequences with exact ground truth
// (vision/twin*.hpp), so the whole pipeline runs with no hardware.
#include <memory>

#include "apps/command.hpp"
#include "apps/experiments/twin_sequences.hpp"

namespace beatsim::app {
namespace {

using experiments::TwinImaging;

// The sequence's settings (bound to the options) and what is parsed before the run.
struct TwinArgs {
  experiments::TwinSequence seq;
  SceneArgs scene;
  std::string deflection = "0:0.5:5";
};

void add_imaging_options(CLI::App& cmd, TwinImaging& a) {
  cmd.add_option("--supersample", a.imaging.supersample, "Samples per pixel side (anti-aliasing), 1..8")
      ->capture_default_str();
  cmd.add_option("--noise", a.imaging.noise_sigma, "Sensor noise sigma, grey levels of 255")
      ->capture_default_str();
  cmd.add_option("--blur", a.imaging.blur_sigma, "Optical blur sigma, px")->capture_default_str();
  cmd.add_option("--lighting-jitter", a.jitter,
                 "Per-frame lighting change: gain 1 +- J, offset +- 100 J, gradients +- 200 J grey levels")
      ->capture_default_str();
  cmd.add_option("--seed", a.seed, "Seed of noise and lighting (reproducible sequences)")
      ->capture_default_str();
}

experiments::TwinSequence sequence(const TwinArgs& args) {
  experiments::TwinSequence seq = args.seq;
  seq.scene = args.scene.scene;
  seq.overrides = args.scene.overrides;
  seq.depths = parse_range(args.deflection, "--deflection");
  return seq;
}

const char* kCsvHelp =
    " then x,y,z,left_u,left_v,right_u,right_v,visible:\nworld mm (membrane rest plane z = 0, centre at the "
    "origin, z towards the cameras), pixels of the\noriginal unrectified images (pixel centres at integers), "
    "visible = seen inside both images.";

void add_common(CLI::App& cmd, TwinArgs& args, const std::string& scene) {
  args.scene.scene = scene;
  add_scene_options(cmd, args.scene);
  cmd.add_option("--rig", args.seq.rig, "Rig YAML file (default: the scene's rig, assets/rigs/default.yaml)");
  cmd.add_option("-o,--out", args.seq.out, "Output directory")->required();
  add_imaging_options(cmd, args.seq.im);
}

// One sub-command: its own arguments (shared with its callback), the scene options when it
// renders a scene, and the run function.
std::pair<CLI::App*, TwinArgs*> sub(CLI::App& twin, const char* name, const std::string& help,
                                    const char* scene, void (*run)(const experiments::TwinSequence&)) {
  auto args = std::make_shared<TwinArgs>();
  CLI::App* cmd = twin.add_subcommand(name, help);
  if (scene) add_common(*cmd, *args, scene);
  cmd->callback([args, run] { run(sequence(*args)); });
  return std::pair{cmd, args.get()};
}

void add_membrane(CLI::App& twin) {
  auto [cmd, args] = sub(
      twin, "membrane",
      std::string("The dotted membrane pushed away from the cameras by a point load, one frame per\n"
                  "deflection of the load point (mm). Reference shape: the clamped thin plate (Roark,\n"
                  "eq. 4.2), independent of the FEM estimator; the top face also slides by (t/2) grad w.\n"
                  "truth.csv: frame,deflection_mm,node (scene dot id)") +
          kCsvHelp + "\nExample: beatsim twin membrane -o out/m --deflection 0:0.5:5 --load 15,0",
      "membrane", experiments::twin_membrane);
  cmd->add_option("--deflection", args->deflection, "Load-point deflections START:STEP:STOP, mm")
      ->capture_default_str();
  cmd->add_option("--load", args->seq.load, "Load point X,Y in mm (in the disc)")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--frames", args->seq.frames,
                  "Frames per deflection (fresh noise and lighting each), default 1");
  cmd->add_flag("!--no-in-plane", args->seq.in_plane, "Out-of-plane reference field only");
}

void add_chessboard(CLI::App& twin) {
  auto [cmd, args] =
      sub(twin, "chessboard",
          std::string("A 9x6 chessboard (inner corners) at random poses that both cameras see whole, for\n"
                      "`beatsim calibrate`; the last frame shows the board flat in the membrane plane,\n"
                      "centred on the origin (for --world). poses.csv: frame, R (row-major, world from\n"
                      "board; corner (i,j) at (i*square, j*square, 0)), t (mm). corners.csv: frame,corner "
                      "(row-major)") +
              kCsvHelp + "\nExample: beatsim twin chessboard -o out/calib --frames 20 --square 10",
          "membrane", experiments::twin_chessboard);
  cmd->add_option("--frames", args->seq.frames, "Board poses, default 20");
  cmd->add_option("--square", args->seq.square, "Square size, mm")->capture_default_str();
  cmd->add_option("--max-tilt", args->seq.max_tilt, "Largest board tilt about its axes, degrees")
      ->capture_default_str();
}

void add_heart(CLI::App& twin) {
  auto [cmd, args] =
      sub(twin, "heart",
          std::string("The textured foam heart patch (vessel-like dark curves), moved on the paper's\n"
                      "trajectory x = 10 cos th, y = 10 sin th, z = 10 (cos th + sin th) mm at --speed\n"
                      "(mean mm/s), or beating (1.2 Hz with harmonics, respiration 0.25 Hz, patch bulging).\n"
                      "truth.csv: frame,time_s,point,u,v (material point on the patch, mm; point 0 is the\n"
                      "centre, on a vessel)") +
              kCsvHelp + "\nExample: beatsim twin heart -o out/heart --frames 60 --motion trajectory",
          "heart_patch", experiments::twin_heart);
  cmd->add_option("--frames", args->seq.frames, "Frames, default 60");
  cmd->add_option("--motion", args->seq.motion, "trajectory or beating")->capture_default_str();
  cmd->add_option("--speed", args->seq.speed, "Mean speed along the paper's trajectory, mm/s")
      ->capture_default_str();
  cmd->add_option("--rate", args->seq.rate, "Camera frame rate, Hz")->capture_default_str();
}

void add_rig(CLI::App& twin) {
  auto [cmd, args] =
      sub(twin, "rig",
          "Writes the twin's default stereo rig, derived from an 8 mm lens on a 1/3\" sensor (640 x 480),\n"
          "two cameras verged on the membrane centre, with small lens tolerances and distortion.\n"
          "The file assets/rigs/default.yaml is this command's output.\n"
          "Example: beatsim twin rig -o assets/rigs/default.yaml --baseline 100 --distance 250",
          nullptr, experiments::twin_rig);
  cmd->add_option("-o,--out", args->seq.out, "Output rig YAML file")->required();
  cmd->add_option("--distance", args->seq.spec.distance, "Rig midpoint to membrane centre, mm")
      ->capture_default_str();
  cmd->add_option("--baseline", args->seq.spec.baseline, "Camera separation, mm")->capture_default_str();
  cmd->add_option("--elevation", args->seq.spec.elevation_deg, "Tilt of the rig about world x, degrees")
      ->capture_default_str();
  cmd->add_option("--focal-mm", args->seq.spec.lens_focal_mm, "Lens focal length, mm")->capture_default_str();
}

const Command command(60, [](CLI::App& root) {
  CLI::App* twin = root.add_subcommand(
      "twin",
      "The digital twin: renders stereo image sequences with exact ground truth by ray casting\n"
      "through the distorted pinhole model (anti-aliasing, blur, sensor noise, lighting changes).\n"
      "Writes DIR/left_%04d.png, DIR/right_%04d.png (from 0), DIR/rig.yaml and ground-truth CSVs.\n"
      "Example: beatsim twin membrane -o out/membrane --deflection 0:0.5:5");
  twin->require_subcommand(1);

  add_membrane(*twin);
  add_chessboard(*twin);
  add_heart(*twin);
  add_rig(*twin);
});

}  // namespace
}  // namespace beatsim::app
