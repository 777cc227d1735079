// apps/experiments/twin_sequences.hpp
// `beatsim twin`: stereo image sequences with exact ground truth, written by the digital twin
// (vision/twin/) so the whole pipeline runs with no hardware: DIR/left_%04d.png,
// DIR/right_%04d.png (from 0), DIR/rig.yaml and ground-truth CSVs. Bad settings throw
// std::invalid_argument naming the option.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vision/twin/renderer.hpp"
#include "vision/twin/rig.hpp"

namespace beatsim::app::experiments {

struct TwinImaging {
  vision::Imaging imaging;
  double jitter = 0.03;  // per-frame lighting change (vision::jittered_lighting)
  std::uint64_t seed = 1;
};

struct TwinSequence {
  std::string scene = "membrane";
  std::vector<std::string> overrides;
  std::string rig;  // empty: the scene's rig
  std::string out;
  int frames = 0;  // 0: the sequence's default
  TwinImaging im;
  // membrane
  std::vector<double> depths{0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5};  // load-point deflections, mm
  std::vector<double> load{0, 0};                                         // load point X, Y (mm)
  bool in_plane = true;
  // chessboard
  double square = 10;    // mm
  double max_tilt = 35;  // degrees
  // heart
  std::string motion = "trajectory";  // or beating
  double speed = 50, rate = 30;       // mm/s, Hz
  // rig
  vision::TwinRigSpec spec;
};

// The dotted membrane under a point load (the twin's clamped plate, eq. 4.2), one frame per depth.
void twin_membrane(const TwinSequence& sequence);
// A chessboard at random poses for `beatsim calibrate`, then the board flat in the membrane plane.
void twin_chessboard(const TwinSequence& sequence);
// The textured heart patch on the paper's trajectory or beating.
void twin_heart(const TwinSequence& sequence);
// The twin's default stereo rig (out: the rig file).
void twin_rig(const TwinSequence& sequence);

}  // namespace beatsim::app::experiments
