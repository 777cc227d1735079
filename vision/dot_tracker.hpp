// vision/dot_tracker.hpp
// Stereo tracking of the membrane's fiducial dots (paper 3.3). Both images are rectified with the
// rig's lookup tables; on the first frame the known layout (dot centres on the membrane plane
// z = 0, world mm) is projected at rest through the rig to seed each dot's identity; the dots are
// then followed in the rectified left image (vision/point_tracker.hpp), and each one is matched
// along its scanline in the rectified right image: candidates within row_tolerance of the left row,
// nearest to the predicted disparity, unambiguous, then triangulated to world mm.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "vision/point_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/tracked.hpp"

namespace beatsim::vision {

struct DotTrackerParams {
  PointTrackParams track;
  double row_tolerance = 1.5;       // px: |y_l - y_r| allowed for a correspondence
  double disparity_gate = 8;        // px: disparity change allowed between frames
  double init_disparity_gate = 25;  // px: on the first frame, around the layout's rest disparity
};

class DotTracker {
 public:
  // layout: dot centres on the membrane plane (world x, y; z = 0), mm.
  DotTracker(const Rectifier& rectifier, std::vector<Eigen::Vector2d> layout, DotTrackerParams params = {});

  // Original (distorted) 8-bit grey images of one stereo frame; sizes must match the rig.
  const TrackedNodes& track(const cv::Mat& left, const cv::Mat& right);
  // The same from already rectified images.
  const TrackedNodes& track_rectified(const cv::Mat& left_rect, const cv::Mat& right_rect);

  const TrackedNodes& result() const { return result_; }
  const cv::Mat& rectified_left() const { return rect_l_; }
  const std::vector<TrackedBlob>& left_tracks() const { return left_.tracks(); }
  // Where the layout at rest projects in the rectified left image (the first-frame seeds).
  const std::vector<Eigen::Vector2d>& seeds() const { return seeds_; }

 private:
  const Rectifier& rect_;
  std::vector<Eigen::Vector2d> layout_;
  DotTrackerParams params_;
  PointTracker left_;
  std::vector<double> disparity_;  // last valid disparity per dot (px), or the rest value
  std::vector<int> disparity_age_;
  std::vector<Eigen::Vector2d> seeds_;
  std::vector<Blob> candidates_;
  BlobWorkspace ws_;
  cv::Mat rect_l_, rect_r_;
  TrackedNodes result_;
  bool started_ = false;
};

}  // namespace beatsim::vision
