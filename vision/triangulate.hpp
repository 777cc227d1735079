// vision/triangulate.hpp
// Triangulation of a rectified correspondence to the world frame (mm). In the rectified pair both
// cameras share f and cy (CALIB_ZERO_DISPARITY), so depth follows from the disparity alone:
// Z = -f Tx / (x_l - x_r - (cx_l - cx_r)) (the Q matrix of cv::stereoRectify), then
// X_world = R_wl R1^T X_rect + t_wl. The row difference y_l - y_r is the epipolar residual (px).
#pragma once

#include <Eigen/Core>

#include "vision/rectify.hpp"

namespace beatsim::vision {

struct Triangulated {
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  // mm
  double row_residual = 0;                          // y_l - y_r in rectified px (epipolar error)
  bool valid = false;                               // positive, finite depth
};

// left, right: rectified pixel coordinates of one point.
Triangulated triangulate(const Rectifier& rectifier, const Eigen::Vector2d& left,
                         const Eigen::Vector2d& right);

// The point in the rectified left camera frame (mm), or NaN-free zero with valid=false.
Triangulated triangulate_rectified_frame(const Rectifier& rectifier, const Eigen::Vector2d& left,
                                         const Eigen::Vector2d& right);

}  // namespace beatsim::vision
