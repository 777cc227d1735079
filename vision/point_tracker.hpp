// vision/point_tracker.hpp
// Follows N known blobs through one image sequence (paper 3.3): constant-velocity prediction, a
// search window and a gate around it, and identity kept by nearest candidate. A blob that is not
// found, is ambiguous (two candidates in the gate), claimed by two tracks, or closer to another
// track's prediction is invalid for that frame: never guessed, never swapped.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "vision/blob.hpp"

namespace beatsim::vision {

struct PointTrackParams {
  BlobParams blob;
  double gate = 8;              // px: max distance between prediction and the blob found
  double init_gate = 25;        // px: the same, on the first frame (seeds are approximate)
  double ambiguity = 1.5;       // a second candidate closer than ambiguity * best is a conflict
  double max_area_ratio = 2.5;  // the blob's area may change by this factor between frames
  double window_margin = 4;     // px beyond the expected blob radius
};

struct TrackedBlob {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // px, last valid
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // px/frame
  double area = 0;
  bool valid = false;   // found in the current frame
  int frames_lost = 0;  // consecutive frames without a valid detection
};

class PointTracker {
 public:
  explicit PointTracker(PointTrackParams params = {}) : params_(params) {}

  // Seeds (px) are approximate first-frame positions; each is matched within init_gate.
  void init(const cv::Mat& gray, const std::vector<Eigen::Vector2d>& seeds);
  // Follows every track into a new frame.
  void track(const cv::Mat& gray);

  const std::vector<TrackedBlob>& tracks() const { return tracks_; }
  const PointTrackParams& params() const { return params_; }

 private:
  void step(const cv::Mat& gray, bool first);

  PointTrackParams params_;
  std::vector<TrackedBlob> tracks_;
  std::vector<Eigen::Vector2d> predicted_;
  std::vector<int> claim_;  // per track: index into found_ or -1
  std::vector<Blob> found_, candidates_;
  BlobWorkspace ws_;
};

// The window around a prediction that holds a blob of `area` displaced by up to `gate`.
cv::Rect search_window(const Eigen::Vector2d& centre, double area, double gate, double margin);

}  // namespace beatsim::vision
