// beatsim calibrate: stereo calibration from board image pairs to a rig file.
#include <cstdio>
#include <iostream>

#include "apps/command.hpp"
#include "vision/calibrate.hpp"
#include "vision/sequence.hpp"

namespace beatsim::app {
namespace {

struct CalibrateArgs {
  std::string left, right, board = "9x6", output, world, model = "standard";
  double square = 30;
  int min_views = 5;
};

// Per view: mono RMS, then what the calibration without that view predicts for it (held out).
void print_views(const vision::CalibrationResult& res) {
  std::printf(
      "view: mono reprojection RMS left / right (px); held out (calibrated without the view): epipolar "
      "and reprojection (px), intrinsics fixed | joint refinement\n");
  for (const auto& v : res.views) {
    if (!v.detected)
      std::printf("  %s | %s: board not found, skipped\n", v.left.c_str(), v.right.c_str());
    else if (v.dropped)
      std::printf("  %s | %s: %.3f / %.3f  outlier, dropped\n", v.left.c_str(), v.right.c_str(), v.error_left,
                  v.error_right);
    else
      std::printf("  %s | %s: %.3f / %.3f; held out %.4f %.4f | %.4f %.4f\n", v.left.c_str(), v.right.c_str(),
                  v.error_left, v.error_right, v.fixed.epipolar, v.fixed.reprojection, v.joint.epipolar,
                  v.joint.reprojection);
  }
  std::printf("views used: %d of %zu\n", res.views_used, res.views.size());
  std::printf(
      "held out, mean: intrinsics fixed epipolar %.4f px reprojection %.4f px; joint %.4f px %.4f px\n",
      res.held_out_fixed.epipolar, res.held_out_fixed.reprojection, res.held_out_joint.epipolar,
      res.held_out_joint.reprojection);
  std::printf("stereo: %s\n", res.joint ? "joint refinement (it predicts held-out views better)"
                                        : "intrinsics fixed from the mono calibrations");
}

void run(const CalibrateArgs& a) {
  const vision::BoardSpec board = vision::BoardSpec::parse(a.board, a.square);
  const vision::DistortionModel model = vision::parse_distortion_model(a.model);
  const auto lf = vision::expand_sequence(a.left, false), rf = vision::expand_sequence(a.right, false);
  vision::CalibrationOptions opt;
  opt.min_views = a.min_views;
  opt.model = model;
  opt.verbose = true;
  vision::CalibrationResult res = vision::calibrate_stereo(lf, rf, board, opt);
  print_views(res);
  std::printf("mono RMS: left %.4f px, right %.4f px\n", res.rms_left, res.rms_right);
  std::printf("stereo RMS: %.4f px\nmean epipolar error: %.4f px\n", res.rms_stereo, res.epipolar_mean);
  std::printf("baseline: %.3f mm; T = (%.3f, %.3f, %.3f) mm\n", res.rig.baseline(), res.rig.T.x(),
              res.rig.T.y(), res.rig.T.z());
  std::printf("left  fx %.3f fy %.3f cx %.3f cy %.3f\n", res.rig.left.K(0, 0), res.rig.left.K(1, 1),
              res.rig.left.K(0, 2), res.rig.left.K(1, 2));
  std::printf("right fx %.3f fy %.3f cx %.3f cy %.3f\n", res.rig.right.K(0, 0), res.rig.right.K(1, 1),
              res.rig.right.K(0, 2), res.rig.right.K(1, 2));
  if (!a.world.empty()) {
    const auto comma = a.world.find(',');
    if (comma == std::string::npos)
      throw std::invalid_argument("--world '" + a.world + "': expected LEFT_IMAGE,RIGHT_IMAGE");
    vision::set_world_from_board(res.rig, a.world.substr(0, comma), a.world.substr(comma + 1), board);
    std::printf("world frame: board centre at (%.3f, %.3f, %.3f) mm in the left camera\n",
                -(res.rig.R_wl.transpose() * res.rig.t_wl).x(),
                -(res.rig.R_wl.transpose() * res.rig.t_wl).y(),
                -(res.rig.R_wl.transpose() * res.rig.t_wl).z());
  }
  vision::write_rig(res.rig, a.output);
  std::printf("wrote %s\n", a.output.c_str());
}

const Command command(41, [](CLI::App& root) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = root.add_subcommand(
      "calibrate",
      "Stereo calibration from pairs of board images (Zhang's method per camera, then the stereo pair).\n"
      "Finds the board with sub-pixel corners in every pair, lists and skips pairs where it fails,\n"
      "calibrates each camera, drops outlier views (per-view RMS > 3x median), fits the extrinsics with\n"
      "the intrinsics fixed, and keeps the joint refinement (intrinsics free) only when a\n"
      "leave-one-view-out check says it predicts unseen views better; prints per view the held-out\n"
      "epipolar and reprojection errors (px), mono/stereo RMS and the mean epipolar error (px).\n"
      "--model: standard (5 coefficients), rational (8) or thin-prism (12). --world LEFT,RIGHT sets the "
      "world\n"
      "frame from a board lying in the membrane plane: origin at the board centre, z towards the\n"
      "cameras. Units: --square in mm, so T and the baseline come out in mm.\n"
      "Example: beatsim calibrate --left 'left*.jpg' --right 'right*.jpg' --board 9x6 --square 30 -o "
      "rig.yaml");
  cmd->add_option("--left", args->left, "Left images: glob ('L*.png') or printf pattern")->required();
  cmd->add_option("--right", args->right, "Right images, in the same order")->required();
  cmd->add_option("--board", args->board,
                  "Board: COLSxROWS chessboard inner corners (9x6) or circlesCOLSxROWS dot grid (circles6x6)")
      ->capture_default_str();
  cmd->add_option("--square", args->square, "Square size or dot spacing, mm")->capture_default_str();
  cmd->add_option("--model", args->model, "Distortion model: standard (5), rational (8), thin-prism (12)")
      ->capture_default_str();
  cmd->add_option("--min-views", args->min_views, "Fewest valid views accepted")->capture_default_str();
  cmd->add_option("--world", args->world, "LEFT,RIGHT image pair with the board in the membrane plane");
  cmd->add_option("-o,--output", args->output, "Rig file to write")->required();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
