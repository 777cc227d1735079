// fem/roark.hpp
// The paper's closed-form force model, kept as the validation oracle: a thin (Kirchhoff) circular
// plate of radius a and thickness t, clamped at its edge, under a concentrated load W
// (Roark's Formulas for Stress and Strain [YB01], flat plates, fixed edge, eccentric load).
//
// Sign convention: deflections are positive in the direction of the load (the paper's eqs. carry
// a minus sign for "downward"). Units: mm, N, MPa.
#pragma once

#include <Eigen/Core>

namespace beatsim::fem {

struct Plate {
  double E = 27.2;  // MPa
  double nu = 0.45;
  double radius = 39.0;    // a, mm
  double thickness = 1.6;  // t, mm
};

// Flexural rigidity D = E t^3 / (12 (1 - nu^2)), N mm.
double flexural_rigidity(const Plate& plate);

// Paper eq. 4.1: deflection at the load point for a load W (N) at radial distance p (mm),
//   y = 3 W (a^2 - p^2)^2 (1 - nu^2) / (4 E pi a^2 t^3).
double roark_deflection_at_load(double W, double p, const Plate& plate);

// Paper eq. 4.2: deflection at the point s for a load W at q (both in-plane, mm, |.| < a),
//   y = 3 W (1 - nu^2) / (4 E pi t^3) [p^2 r2^2 / a^2 - r1^2 (1 + 2 ln(p r2 / (a r1)))],
// r1 = |s - q|, r2 = |s - q'| with q' = (a^2/p^2) q the image of the load in the rim. Evaluated
// through p r2 = |p s - a^2 q/p| so that p -> 0 (central load) and s -> q (r1 -> 0) are exact.
double roark_deflection(double W, const Eigen::Vector2d& q, const Eigen::Vector2d& s, const Plate& plate);

// Central load special case: y_max = W a^2 / (16 pi D) (Timoshenko & Woinowsky-Krieger).
double roark_center_deflection(double W, const Plate& plate);

// Inverse of eq. 4.1: the load at radius p that deflects the load point by y (mm).
double roark_force_from_deflection(double y, double p, const Plate& plate);

// Inverse of eq. 4.2: the load at q that deflects the point s by y. Throws std::domain_error
// where s is on the rim (no deflection there to invert).
double roark_force_from_deflection(double y, const Eigen::Vector2d& q, const Eigen::Vector2d& s,
                                   const Plate& plate);

}  // namespace beatsim::fem
