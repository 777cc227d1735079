// tests/vision/test_rigs.hpp
// The hand-built stereo rigs of the vision tests: values as a calibration would give, written out so
// the tests do not depend on the calibration they check.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "vision/rig.hpp"

namespace beatsim::vision::test_render {

// Strong, unequal lens distortion and a rotated, offset world frame: for the camera model,
// rectification and rig-file round trips.
inline StereoRig distorted_rig() {
  StereoRig rig;
  rig.image_width = 640;
  rig.image_height = 480;
  rig.left.K << 820, 0, 322, 0, 818, 236, 0, 0, 1;
  rig.right.K << 812, 0, 317, 0, 813, 244, 0, 0, 1;
  rig.left.D << -0.21, 0.12, 0.0012, -0.0008, -0.02;
  rig.right.D << -0.18, 0.09, -0.0006, 0.0011, 0.01;
  rig.R = Eigen::AngleAxisd(0.08, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  rig.T << -60, 0.8, 1.5;
  rig.R_wl = Eigen::AngleAxisd(2.9, Eigen::Vector3d(1, 0.05, 0.02).normalized()).toRotationMatrix();
  rig.t_wl << 3, -4, 250;
  return rig;
}

// The dotted-membrane rig of the tracker tests.
inline StereoRig membrane_rig() {
  StereoRig rig;
  rig.image_width = 640;
  rig.image_height = 480;
  rig.left.K << 800, 0, 318, 0, 800, 242, 0, 0, 1;
  rig.right.K << 805, 0, 325, 0, 804, 236, 0, 0, 1;
  rig.left.D << -0.12, 0.05, 0.0005, -0.0003, 0;
  rig.right.D << -0.1, 0.04, -0.0004, 0.0002, 0;
  // Both cameras 250 mm above the membrane looking down at its centre (world z towards the cameras), right
  // camera 60 mm to the side, toed in to look at the membrane centre.
  rig.R = Eigen::AngleAxisd(0.12, Eigen::Vector3d::UnitY()).toRotationMatrix();
  rig.T << -60, 0.3, 4;
  rig.R_wl = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  rig.t_wl << -30, 0, 250;
  return rig;
}

}  // namespace beatsim::vision::test_render
