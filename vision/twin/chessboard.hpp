// vision/twin/chessboard.hpp
// A printed chessboard for the digital twin's calibration sequences, and a generator of board
// poses that keep the whole board inside both views (the true poses are the ground truth).
// Board frame: inner corner (i, j) at (i square, j square, 0), i along the columns; the board
// shows (cols + 1) x (rows + 1) squares on a white sheet with a one-square margin.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "vision/twin/renderer.hpp"

namespace beatsim::vision {

struct TwinChessboard {
  int cols = 9;                                     // inner corners per row (OpenCV patternSize.width)
  int rows = 6;                                     // inner corners per column
  double square = 10.0;                             // mm
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world from board
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // mm
  float black = 0.06f, white = 0.9f, background = 0.3f;
};

class ChessboardSurface final : public TwinSurface {
 public:
  explicit ChessboardSurface(TwinChessboard board);  // throws std::invalid_argument
  Eigen::Vector3d position(const Eigen::Vector2d& uv) const override;
  bool initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                     double& s) const override;
  float albedo(const Eigen::Vector2d& uv) const override;
  float background() const override { return b_.background; }

  // World positions of the inner corners, row by row (OpenCV's object-point order).
  std::vector<Eigen::Vector3d> corners() const;

 private:
  TwinChessboard b_;
};

// `count` random board poses (tilts up to `max_tilt_deg` about the board axes, turns up to 25
// degrees, shifts of a few cm) near the membrane plane such that every inner corner, with a
// one-square margin, is seen by both cameras at least `margin_px` inside the image and the board
// faces both cameras. Deterministic in `seed`; throws std::invalid_argument if the rig cannot
// see such poses.
std::vector<TwinChessboard> chessboard_poses(const StereoRig& rig, const TwinChessboard& board, int count,
                                             std::uint64_t seed, double max_tilt_deg = 35,
                                             double margin_px = 20);

}  // namespace beatsim::vision
