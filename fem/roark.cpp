#include "fem/roark.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace beatsim::fem {

double flexural_rigidity(const Plate& plate) {
  return plate.E * std::pow(plate.thickness, 3) / (12.0 * (1.0 - plate.nu * plate.nu));
}

double roark_deflection_at_load(double W, double p, const Plate& plate) {
  const double a2 = plate.radius * plate.radius;
  const double c = a2 - p * p;
  return 3.0 * W * c * c * (1.0 - plate.nu * plate.nu) /
         (4.0 * plate.E * std::numbers::pi * a2 * std::pow(plate.thickness, 3));
}

double roark_deflection(double W, const Eigen::Vector2d& q, const Eigen::Vector2d& s, const Plate& plate) {
  const double a = plate.radius;
  const double a2 = a * a;
  const double p = q.norm();
  // Unit direction of the load; any direction serves for a central load (p r2 -> a^2).
  const Eigen::Vector2d q_hat = p > 0 ? Eigen::Vector2d(q / p) : Eigen::Vector2d(1.0, 0.0);
  const double p_r2 = (p * s - a2 * q_hat).norm();
  const double r1 = (s - q).norm();
  const double log_term = r1 > 0 ? r1 * r1 * (1.0 + 2.0 * std::log(p_r2 / (a * r1))) : 0.0;
  const double bracket = p_r2 * p_r2 / a2 - log_term;
  return 3.0 * W * (1.0 - plate.nu * plate.nu) /
         (4.0 * plate.E * std::numbers::pi * std::pow(plate.thickness, 3)) * bracket;
}

double roark_center_deflection(double W, const Plate& plate) {
  return W * plate.radius * plate.radius / (16.0 * std::numbers::pi * flexural_rigidity(plate));
}

double roark_force_from_deflection(double y, double p, const Plate& plate) {
  const double unit = roark_deflection_at_load(1.0, p, plate);
  if (!(unit > 0)) throw std::domain_error("roark: the load point lies on or outside the rim");
  return y / unit;
}

double roark_force_from_deflection(double y, const Eigen::Vector2d& q, const Eigen::Vector2d& s,
                                   const Plate& plate) {
  const double unit = roark_deflection(1.0, q, s, plate);
  if (!(unit > 0)) throw std::domain_error("roark: the measured point lies on or outside the rim");
  return y / unit;
}

}  // namespace beatsim::fem
