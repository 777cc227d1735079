// vision/tracked.hpp
// What vision hands to the next stage: 3-D points in the world frame (mm) with a validity flag and
// a quality measure, one per tracked dot (index = dot index of the layout) or correlation point.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace beatsim::vision {

struct TrackedPoint {
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  // mm; zero when invalid (never NaN)
  Eigen::Vector2d left = Eigen::Vector2d::Zero();   // rectified left px
  Eigen::Vector2d right = Eigen::Vector2d::Zero();  // rectified right px
  double row_residual = 0;                          // epipolar residual y_l - y_r (px)
  double quality = 0;                               // tracker-specific: higher is better
  bool valid = false;
};

struct TrackedNodes {
  int frame = 0;
  std::vector<TrackedPoint> points;
};

}  // namespace beatsim::vision
