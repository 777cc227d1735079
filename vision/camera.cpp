// vision/camera.cpp
#include "vision/camera.hpp"

namespace beatsim::vision {

Eigen::Vector2d project(const Camera& camera, const Eigen::Vector3d& x_cam) {
  const double x = x_cam.x() / x_cam.z(), y = x_cam.y() / x_cam.z();
  const auto& D = camera.D;
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (D(0) + r2 * (D(1) + r2 * D(4)));
  const double xd = x * radial + 2 * D(2) * x * y + D(3) * (r2 + 2 * x * x);
  const double yd = y * radial + D(2) * (r2 + 2 * y * y) + 2 * D(3) * x * y;
  const auto& K = camera.K;
  return {K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2)};
}

Eigen::Vector3d world_to_left(const StereoRig& rig, const Eigen::Vector3d& x_world) {
  return rig.R_wl.transpose() * (x_world - rig.t_wl);
}

Eigen::Vector3d world_to_right(const StereoRig& rig, const Eigen::Vector3d& x_world) {
  return rig.R * world_to_left(rig, x_world) + rig.T;
}

}  // namespace beatsim::vision
