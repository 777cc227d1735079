// vision/camera.hpp
// Pinhole projection with every OpenCV distortion model (the one cv::projectPoints and
// cv::undistortPoints use: 4, 5, 8, 12 or 14 coefficients), and the rig's frame changes.
// Allocation-free; for single points.
#pragma once

#include <Eigen/Core>

#include "vision/rig.hpp"

namespace beatsim::vision {

// Normalised undistorted (x/z, y/z) -> normalised distorted image point, OpenCV's model
// (calib3d docs, "Detailed description"): r^2 = x^2 + y^2,
//   x'' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//         + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4,   (y'' likewise with p1, p2 swapped, s3, s4)
// then the tilted-sensor projection of tau_x, tau_y (cv::detail::computeTiltProjectionMatrix).
// Missing coefficients are zero.
Eigen::Vector2d apply_distortion(const Eigen::VectorXd& D, const Eigen::Vector2d& undistorted);

// The inverse, by OpenCV's fixed-point scheme (cv::undistortPoints) run to convergence (1e-14)
// instead of OpenCV's default 5 iterations.
Eigen::Vector2d remove_distortion(const Eigen::VectorXd& D, const Eigen::Vector2d& distorted);

// x_cam: a point in the camera frame (mm, z > 0). Returns the distorted pixel.
Eigen::Vector2d project(const Camera& camera, const Eigen::Vector3d& x_cam);

// World (mm) to the left / right camera frames of a rig.
Eigen::Vector3d world_to_left(const StereoRig& rig, const Eigen::Vector3d& x_world);
Eigen::Vector3d world_to_right(const StereoRig& rig, const Eigen::Vector3d& x_world);

}  // namespace beatsim::vision
