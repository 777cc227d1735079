// vision/twin/camera.hpp
// OpenCV's camera model as plain functions, for the digital twin's exact ground truth: the
// forward projection (what cv::projectPoints computes) and its inverse, a pixel's viewing ray.
// Pixel centres are at integer coordinates (OpenCV convention).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "vision/rig.hpp"

namespace beatsim::vision {

// Camera-frame point (mm, z > 0) to pixel through the pinhole and the Brown-Conrady distortion
// k1 k2 p1 p2 k3 (OpenCV calib3d "Detailed description"):
//   x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), y' likewise, u = K [x' y' 1].
Eigen::Vector2d project_distorted(const Camera& cam, const Eigen::Vector3d& X_cam);

// The unit viewing ray (camera frame, z > 0) through a pixel: Newton on the forward distortion
// to 1e-13 (not OpenCV's fixed-point undistortPoints, which is approximate). Empty where the
// model cannot be inverted on its monotonic branch (extreme corners of strong distortion).
std::optional<Eigen::Vector3d> pixel_ray(const Camera& cam, const Eigen::Vector2d& px);

// A camera's pose in the world: X_w = R_wc X_c + centre.
struct CameraPose {
  Eigen::Matrix3d R_wc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};
CameraPose left_pose(const StereoRig& rig);
CameraPose right_pose(const StereoRig& rig);  // from R, T: R_wr = R_wl R^T, c_r = t_wl - R_wr T

// A world point seen by the rig: its exact projections in the original (unrectified) images.
struct PointTruth {
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  // mm
  Eigen::Vector2d left = Eigen::Vector2d::Zero();   // px
  Eigen::Vector2d right = Eigen::Vector2d::Zero();  // px
  bool in_left = false;                             // in front of the camera and inside the image
  bool in_right = false;
};
PointTruth observe(const StereoRig& rig, const Eigen::Vector3d& X_world);

}  // namespace beatsim::vision
