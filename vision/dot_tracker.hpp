// vision/dot_tracker.hpp
// Stereo tracking of the membrane's fiducial dots (paper 3.3). On the first frame the known layout
// (dot centres on the membrane plane z = 0, world mm) is projected at rest through the rig to seed
// each dot's identity, and the dots' polarity (dark on light rubber or bright on dark) is decided
// from the blobs found at those seeds under both polarities. The dots are then followed in the
// left image (constant-velocity prediction, a gate, identity kept by nearest blob, never guessed
// nor swapped) and each one is matched along its scanline in the right image: candidates within
// row_tolerance of the left row, nearest to the predicted disparity, unambiguous, then
// triangulated to world mm.
//
// Blobs are found in the original images and only their centroids are rectified (the rig's exact
// point mapping): no image is resampled, and a dot that a camera sees whole is tracked even where
// the rectified image would crop it (near the rim, in the image corners). The residual of mapping
// the centroid instead of the blob is second order in the blob size (below 0.001 px here).
//
// A dot that is only partly visible (an instrument half covers it, the image border cuts it) is
// flagged `partial` and left invalid, never located from what is left of it: its blob is cut by
// the window, is not centrally symmetric, has an occluder edge in its surround, or has lost area
// against the dot's own history (on the first frame, against the median dot).
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "vision/blob.hpp"
#include "vision/point_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/tracked.hpp"

namespace beatsim::vision {

// PointTrackParams with the polarity left to the images.
inline PointTrackParams automatic_polarity_params() {
  PointTrackParams p;
  p.blob.polarity = Polarity::automatic;
  return p;
}

struct DotTrackerParams {
  PointTrackParams track = automatic_polarity_params();  // blob, gates, ambiguity, window margin
  double row_tolerance = 1.5;                            // px: |y_l - y_r| allowed for a correspondence
  double disparity_gate = 8;                             // px: disparity change allowed between frames
  double init_disparity_gate = 25;  // px: on the first frame, around the layout's rest disparity
  // A blob is the whole dot only with symmetry >= min_symmetry, clutter <= max_clutter and an area
  // within a factor partial_area_ratio of the dot's reference (a half-covered dot has half).
  double min_symmetry = 0.88;
  double max_clutter = 0.12;
  double partial_area_ratio = 0.75;
};

enum class DotStatus { tracked, partial, lost };

class DotTracker {
 public:
  // layout: dot centres on the membrane plane (world x, y; z = 0), mm.
  DotTracker(const Rectifier& rectifier, std::vector<Eigen::Vector2d> layout, DotTrackerParams params = {});

  // Original (distorted) 8-bit grey images of one stereo frame; sizes must match the rig.
  const TrackedNodes& track(const cv::Mat& left, const cv::Mat& right);

  const TrackedNodes& result() const { return result_; }
  // Per dot: tracked (valid), partial (seen but not whole: invalid) or lost.
  const std::vector<DotStatus>& status() const { return status_; }
  // The polarity in use: the one given, or after the first frame the one the images chose.
  Polarity polarity() const { return blob_.polarity; }
  // How the first frame voted (counts are zero when the polarity was given).
  const PolarityChoice& polarity_choice() const { return choice_; }
  // Where the layout at rest projects in the original left image (the first-frame seeds).
  const std::vector<Eigen::Vector2d>& seeds() const { return seeds_l_; }

 private:
  struct Dot {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();  // original left px, last whole detection
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // px/frame
    double area = 0, area_right = 0;                     // reference areas (px^2), 0: none yet
    int frames_lost = 0;
    double disparity = 0;  // rectified, last valid (or the layout's rest value)
    int disparity_age = 0;
  };
  void start(const cv::Mat& left, const cv::Mat& right);
  bool whole(const Blob& b, double reference) const;
  void match_right(std::size_t i, const Blob& left_blob, const cv::Mat& right, bool first);

  const Rectifier& rect_;
  std::vector<Eigen::Vector2d> layout_;
  DotTrackerParams params_;
  BlobParams blob_;
  PolarityChoice choice_;
  std::vector<Eigen::Vector2d> seeds_l_, seeds_r_;
  double first_radius_ = 0;  // px: the largest dot radius the first-frame windows allow for
  std::vector<Dot> dots_;
  std::vector<DotStatus> status_;
  // Per-frame scratch.
  std::vector<Eigen::Vector2d> predicted_;
  std::vector<Blob> found_, candidates_;
  std::vector<Eigen::Vector2d> candidates_rect_;
  std::vector<int> claim_;  // per dot: 1 found, 0 none, -1 claimed by two
  BlobWorkspace ws_;
  TrackedNodes result_;
  bool started_ = false;
};

}  // namespace beatsim::vision
