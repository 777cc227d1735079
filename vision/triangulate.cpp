// vision/triangulate.cpp
#include "vision/triangulate.hpp"

#include <cmath>

namespace beatsim::vision {

Triangulated triangulate_rectified_frame(const Rectifier& r, const Eigen::Vector2d& left,
                                         const Eigen::Vector2d& right) {
  Triangulated t;
  t.row_residual = left.y() - right.y();
  const double disparity = (left.x() - r.cx(Side::left)) - (right.x() - r.cx(Side::right));
  const double depth = -r.f_tx() / disparity;
  if (!std::isfinite(depth) || !(depth > 0) || !std::isfinite(t.row_residual)) return t;
  const double f = r.focal();
  // The mean row of both views: the best estimate under equal noise in y_l and y_r.
  const double y = 0.5 * (left.y() + right.y());
  t.world = Eigen::Vector3d((left.x() - r.cx(Side::left)) * depth / f, (y - r.cy()) * depth / f, depth);
  t.valid = t.world.allFinite();
  if (!t.valid) t.world.setZero();
  return t;
}

Triangulated triangulate(const Rectifier& r, const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
  Triangulated t = triangulate_rectified_frame(r, left, right);
  if (!t.valid) return t;
  t.world = r.rig().R_wl * (r.R1().transpose() * t.world) + r.rig().t_wl;
  return t;
}

}  // namespace beatsim::vision
