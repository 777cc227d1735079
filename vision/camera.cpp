// vision/camera.cpp
#include "vision/camera.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>

namespace beatsim::vision {
namespace {

// The 14 coefficients with zeros for what the model leaves out.
std::array<double, 14> full(const Eigen::VectorXd& D) {
  std::array<double, 14> k{};
  for (Eigen::Index i = 0; i < D.size() && i < 14; ++i) k[static_cast<size_t>(i)] = D(i);
  return k;
}

// OpenCV's tilted-sensor matrix (cv::detail::computeTiltProjectionMatrix, Louhichi et al. 2007,
// "Self-calibration of Scheimpflug cameras"): rotate by tau_x about x and tau_y about y, then
// project back onto the sensor along the optical axis.
Eigen::Matrix3d tilt(double tau_x, double tau_y) {
  const double cx = std::cos(tau_x), sx = std::sin(tau_x), cy = std::cos(tau_y), sy = std::sin(tau_y);
  Eigen::Matrix3d rot_x, rot_y;
  rot_x << 1, 0, 0, 0, cx, sx, 0, -sx, cx;
  rot_y << cy, 0, -sy, 0, 1, 0, sy, 0, cy;
  const Eigen::Matrix3d rot = rot_y * rot_x;
  Eigen::Matrix3d proj_z;
  proj_z << rot(2, 2), 0, -rot(0, 2), 0, rot(2, 2), -rot(1, 2), 0, 0, 1;
  return proj_z * rot;
}

}  // namespace

Eigen::Vector2d apply_distortion(const Eigen::VectorXd& D, const Eigen::Vector2d& p) {
  const std::array<double, 14> k = full(D);
  const double x = p.x(), y = p.y(), r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + k[0] * r2 + k[1] * r4 + k[4] * r6) / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
  double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r4;
  double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r4;
  if (k[12] != 0 || k[13] != 0) {
    const Eigen::Vector3d t = tilt(k[12], k[13]) * Eigen::Vector3d(xd, yd, 1);
    const double inv = t.z() != 0 ? 1 / t.z() : 1;
    xd = inv * t.x();
    yd = inv * t.y();
  }
  return {xd, yd};
}

Eigen::Vector2d remove_distortion(const Eigen::VectorXd& D, const Eigen::Vector2d& p) {
  const std::array<double, 14> k = full(D);
  double x0 = p.x(), y0 = p.y();
  if (k[12] != 0 || k[13] != 0) {
    const Eigen::Vector3d u = tilt(k[12], k[13]).inverse() * Eigen::Vector3d(x0, y0, 1);
    const double inv = u.z() != 0 ? 1 / u.z() : 1;
    x0 = inv * u.x();
    y0 = inv * u.y();
  }
  double x = x0, y = y0;
  for (int it = 0; it < 100; ++it) {
    const double px = x, py = y;
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double icdist = (1 + k[5] * r2 + k[6] * r4 + k[7] * r6) / (1 + k[0] * r2 + k[1] * r4 + k[4] * r6);
    if (!(icdist > 0)) return {std::nan(""), std::nan("")};  // outside the model's monotonic range
    const double dx = 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r4;
    const double dy = k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r4;
    x = (x0 - dx) * icdist;
    y = (y0 - dy) * icdist;
    if (std::abs(x - px) + std::abs(y - py) < 1e-14) break;
  }
  return {x, y};
}

Eigen::Vector2d project(const Camera& camera, const Eigen::Vector3d& x_cam) {
  const Eigen::Vector2d d = apply_distortion(camera.D, {x_cam.x() / x_cam.z(), x_cam.y() / x_cam.z()});
  const auto& K = camera.K;
  return {K(0, 0) * d.x() + K(0, 1) * d.y() + K(0, 2), K(1, 1) * d.y() + K(1, 2)};
}

Eigen::Vector3d world_to_left(const StereoRig& rig, const Eigen::Vector3d& x_world) {
  return rig.R_wl.transpose() * (x_world - rig.t_wl);
}

Eigen::Vector3d world_to_right(const StereoRig& rig, const Eigen::Vector3d& x_world) {
  return rig.R * world_to_left(rig, x_world) + rig.T;
}

}  // namespace beatsim::vision
