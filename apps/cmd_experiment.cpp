// beatsim experiment indentation|trajectory|beating: the paper's experiments end to end.
#include <iostream>

#include "apps/command.hpp"
#include "apps/experiments/experiments.hpp"

namespace beatsim::app {
namespace {

void add_common(CLI::App& cmd, experiments::Options& o) {
  cmd.add_option("-o,--output", o.out, "Output directory (the experiment writes into DIR/<experiment>/)")
      ->capture_default_str();
  cmd.add_option("--scene", o.scene, "Scene file or built-in name (default: the experiment's own)");
  cmd.add_option("--set", o.overrides, "Override a scene key, e.g. --set material.E=20; repeatable");
  cmd.add_flag("--quick", o.quick, "Shortened run (fewer steps and frames), for tests and a first look");
  cmd.add_option("--supersample", o.supersample, "Twin anti-aliasing: samples per pixel side (1-8)")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  cmd.add_option("--seed", o.seed, "Seed of the twin's noise and the sensor's noise")->capture_default_str();
  cmd.add_flag("!--no-charts", o.charts, "Skip the PNG charts (they need an X server, e.g. xvfb-run)");
}

// Recorded stereo frames in place of the twin, for the SSD experiments.
void add_recorded(CLI::App& cmd, experiments::Options& o) {
  auto* l =
      cmd.add_option("--left", o.left, "Recorded left images (printf pattern or glob) in place of the twin");
  cmd.add_option("--right", o.right, "Recorded right images")->needs(l);
  cmd.add_option("--stereo-video", o.stereo_video,
                 "A side-by-side stereo video (left | right) in place of the twin")
      ->excludes(l);
  cmd.add_option("--rig", o.rig, "Rig file of the recorded frames (beatsim calibrate or beatsim rig import)");
  cmd.add_option("--seed-px", o.seed_px, "U,V: the pixel to track in the first left image as recorded");
  cmd.add_option("--fps", o.fps, "Frame rate of the recorded frames")->capture_default_str();
}

void print(const experiments::Result& r) {
  for (const auto& [key, value] : r.metrics) std::cout << key << " = " << value << "\n";
}

const Command command(30, [](CLI::App& root) {
  CLI::App* cmd = root.add_subcommand(
      "experiment",
      "The paper's experiments end to end on the digital twin (or recorded frames):\n"
      "  indentation  5.1: a rigid tip indents the membrane 0-5 mm; vision tracks the 31 dots; FEM\n"
      "               (prescribed and regularised) and Roark forces against the force sensor\n"
      "  trajectory   5.2: SSD tracking of a vessel on the foam heart moved at 50 mm/s\n"
      "  beating      a beating heart tracked, its motion predicted, residual in the stabilised frame\n"
      "Example: beatsim experiment indentation -o out");
  cmd->require_subcommand(1);
  auto ind = std::make_shared<experiments::Options>();
  CLI::App* a = cmd->add_subcommand("indentation",
                                    "Experiment 5.1 (paper Figs. 6, 7). With --left/--right/--rig it runs on "
                                    "recorded frames: frame 0 at rest, one frame per step; --robot CSV "
                                    "'frame,deflection_mm' and --sensor CSV 'frame,force_N' are optional.");
  add_common(*a, *ind);
  a->add_option("--left", ind->left, "Recorded left images (printf pattern or glob) in place of the twin");
  a->add_option("--right", ind->right, "Recorded right images");
  a->add_option("--rig", ind->rig, "Rig file of the recorded frames");
  a->add_option("--robot", ind->robot_csv, "CSV frame,deflection_mm: the robot's indentation per frame");
  a->add_option("--sensor", ind->sensor_csv, "CSV frame,force_N: the force sensor per frame");
  a->callback([ind] { print(experiments::indentation(*ind)); });

  auto tra = std::make_shared<experiments::Options>();
  CLI::App* b = cmd->add_subcommand("trajectory", "Experiment 5.2 (paper Fig. 9): one loop, 60 frames");
  add_common(*b, *tra);
  add_recorded(*b, *tra);
  b->add_option("--robot", tra->robot_csv,
                "CSV frame,x_mm,y_mm,z_mm: the commanded motion per recorded frame");
  b->callback([tra] { print(experiments::trajectory(*tra)); });

  auto bea = std::make_shared<experiments::Options>();
  CLI::App* c = cmd->add_subcommand("beating",
                                    "Beating heart (paper Fig. 11), tracked for 20 s with a 0.5 s occlusion; "
                                    "adaptive harmonic prediction of heartbeat and respiration");
  add_common(*c, *bea);
  c->add_option("--motion", bea->motion,
                "synthetic (pulsatile model), uestc-invivo, uestc-phantom (recorded heart motion from "
                "../shared/data) or a CSV with columns frame,poi_x,poi_y,poi_z (mm, 25 fps)")
      ->capture_default_str();
  add_recorded(*c, *bea);
  c->callback([bea] { print(experiments::beating(*bea)); });
});

}  // namespace
}  // namespace beatsim::app
