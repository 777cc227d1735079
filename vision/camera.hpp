// vision/camera.hpp
// Pinhole projection with OpenCV's 5-coefficient distortion (Brown-Conrady: k1 k2 p1 p2 k3), the
// model cv::projectPoints uses, and the rig's frame changes. Allocation-free; for single points.
#pragma once

#include <Eigen/Core>

#include "vision/rig.hpp"

namespace beatsim::vision {

// x_cam: a point in the camera frame (mm, z > 0). Returns the distorted pixel (OpenCV model:
// x' = x/z, r^2 = x'^2 + y'^2, x'' = x'(1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x'y' + p2 (r^2 + 2x'^2), ...).
Eigen::Vector2d project(const Camera& camera, const Eigen::Vector3d& x_cam);

// World (mm) to the left / right camera frames of a rig.
Eigen::Vector3d world_to_left(const StereoRig& rig, const Eigen::Vector3d& x_world);
Eigen::Vector3d world_to_right(const StereoRig& rig, const Eigen::Vector3d& x_world);

}  // namespace beatsim::vision
