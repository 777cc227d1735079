#include "vision/twin/plate.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace beatsim::vision {

double plate_deflection_at_load(const ClampedPlate& plate, double W, double p) {
  const double a2 = plate.radius * plate.radius;
  const double c = a2 - p * p;
  return 3.0 * W * c * c * (1.0 - plate.nu * plate.nu) /
         (4.0 * plate.E * std::numbers::pi * a2 * std::pow(plate.thickness, 3));
}

double plate_deflection(const ClampedPlate& plate, double W, const Eigen::Vector2d& q,
                        const Eigen::Vector2d& s) {
  const double a = plate.radius;
  const double a2 = a * a;
  const double p = q.norm();
  // Any direction serves for a central load (p r2 -> a^2).
  const Eigen::Vector2d q_hat = p > 0 ? Eigen::Vector2d(q / p) : Eigen::Vector2d(1.0, 0.0);
  const double p_r2 = (p * s - a2 * q_hat).norm();
  const double r1 = (s - q).norm();
  const double log_term = r1 > 0 ? r1 * r1 * (1.0 + 2.0 * std::log(p_r2 / (a * r1))) : 0.0;
  const double bracket = p_r2 * p_r2 / a2 - log_term;
  return 3.0 * W * (1.0 - plate.nu * plate.nu) /
         (4.0 * plate.E * std::numbers::pi * std::pow(plate.thickness, 3)) * bracket;
}

DisplacementField point_load_field(const ClampedPlate& plate, double depth, const Eigen::Vector2d& q,
                                   bool in_plane) {
  if (!(q.norm() < plate.radius))
    throw std::invalid_argument("--load: the load point must lie inside the disc");
  if (depth == 0) return {};
  const double W = depth / plate_deflection_at_load(plate, 1.0, q.norm());
  return [plate, W, q, in_plane](double x, double y) {
    const auto w = [&](double u, double v) { return plate_deflection(plate, W, q, Eigen::Vector2d(u, v)); };
    Eigen::Vector3d d(0, 0, -w(x, y));
    constexpr double h = 1e-4;  // mm, central differences for grad w
    if (in_plane && std::hypot(x, y) + h < plate.radius) {
      d.x() = plate.thickness / 2 * (w(x + h, y) - w(x - h, y)) / (2 * h);
      d.y() = plate.thickness / 2 * (w(x, y + h) - w(x, y - h)) / (2 * h);
    }
    return d;
  };
}

}  // namespace beatsim::vision
