#include "vision/twin/camera.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace beatsim::vision {
namespace {

// Normalised undistorted (x, y) -> normalised distorted, and its Jacobian.
Eigen::Vector2d distort(const Eigen::Matrix<double, 5, 1>& D, const Eigen::Vector2d& p,
                        Eigen::Matrix2d* J = nullptr) {
  const double k1 = D(0), k2 = D(1), p1 = D(2), p2 = D(3), k3 = D(4);
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d out(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (J) {
    const double dR = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d radial / d r^2
    (*J)(0, 0) = radial + 2 * x * x * dR + 2 * p1 * y + 6 * p2 * x;
    (*J)(0, 1) = 2 * x * y * dR + 2 * p1 * x + 2 * p2 * y;
    (*J)(1, 0) = (*J)(0, 1);
    (*J)(1, 1) = radial + 2 * y * y * dR + 6 * p1 * y + 2 * p2 * x;
  }
  return out;
}

}  // namespace

Eigen::Vector2d project_distorted(const Camera& cam, const Eigen::Vector3d& X) {
  const Eigen::Vector2d d = distort(cam.D, Eigen::Vector2d(X.x() / X.z(), X.y() / X.z()));
  return {cam.K(0, 0) * d.x() + cam.K(0, 1) * d.y() + cam.K(0, 2), cam.K(1, 1) * d.y() + cam.K(1, 2)};
}

std::optional<Eigen::Vector3d> pixel_ray(const Camera& cam, const Eigen::Vector2d& px) {
  const double yd = (px.y() - cam.K(1, 2)) / cam.K(1, 1);
  const double xd = (px.x() - cam.K(0, 2) - cam.K(0, 1) * yd) / cam.K(0, 0);
  const Eigen::Vector2d target(xd, yd);
  Eigen::Vector2d p = target;
  Eigen::Matrix2d J;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = distort(cam.D, p, &J) - target;
    if (!(J.determinant() > 0)) return std::nullopt;  // left the monotonic branch
    const Eigen::Vector2d step = J.inverse() * r;
    p -= step;
    if (step.norm() < 1e-13) {
      if ((distort(cam.D, p) - target).norm() > 1e-10) return std::nullopt;
      return Eigen::Vector3d(p.x(), p.y(), 1.0).normalized();
    }
  }
  return std::nullopt;
}

CameraPose left_pose(const StereoRig& rig) { return {rig.R_wl, rig.t_wl}; }

CameraPose right_pose(const StereoRig& rig) {
  const Eigen::Matrix3d R_wr = rig.R_wl * rig.R.transpose();
  return {R_wr, rig.t_wl - R_wr * rig.T};
}

PointTruth observe(const StereoRig& rig, const Eigen::Vector3d& X_world) {
  PointTruth t;
  t.world = X_world;
  const auto see = [&](const Camera& cam, const CameraPose& pose, Eigen::Vector2d& px) {
    const Eigen::Vector3d Xc = pose.R_wc.transpose() * (X_world - pose.centre);
    if (!(Xc.z() > 0)) {
      px.setZero();  // not seen; nothing non-finite leaves the module
      return false;
    }
    px = project_distorted(cam, Xc);
    return px.x() >= -0.5 && px.y() >= -0.5 && px.x() <= rig.image_width - 0.5 &&
           px.y() <= rig.image_height - 0.5;
  };
  t.in_left = see(rig.left, left_pose(rig), t.left);
  t.in_right = see(rig.right, right_pose(rig), t.right);
  return t;
}

}  // namespace beatsim::vision
