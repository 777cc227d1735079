// vision/twin/plate.hpp
// The world's closed forms for the clamped membrane: a thin (Kirchhoff) circular plate of radius a
// and thickness t, clamped at its rim, under a concentrated load (Roark's Formulas for Stress and
// Strain [YB01], flat plates, fixed edge, eccentric load; seed paper eqs. 4.1, 4.2).
//
// A declared, deliberate duplicate of fem/roark: the twin is the world and shares no code with the
// estimators, so truth stays independent of them; tests/vision/twin/plate_test.cpp holds the two
// against each other. Deflections are positive along the load. Units: mm, N, MPa.
#pragma once

#include <Eigen/Core>

#include "vision/twin/membrane.hpp"

namespace beatsim::vision {

struct ClampedPlate {
  double E = 27.2;  // MPa
  double nu = 0.45;
  double radius = 39.0;    // a, mm
  double thickness = 1.6;  // t, mm
};

// Eq. 4.1: deflection of the load point for a load W (N) at radial distance p (mm),
//   y = 3 W (a^2 - p^2)^2 (1 - nu^2) / (4 E pi a^2 t^3).
double plate_deflection_at_load(const ClampedPlate& plate, double W, double p);

// Eq. 4.2, the plate's Green's function: deflection at s for a load W at q (in-plane, |.| < a),
//   y = 3 W (1 - nu^2) / (4 E pi t^3) [p^2 r2^2 / a^2 - r1^2 (1 + 2 ln(p r2 / (a r1)))],
// r1 = |s - q|, r2 = |s - q'|, q' = (a^2/p^2) q; evaluated through p r2 = |p s - a^2 q/p| so that a
// central load (p -> 0) and s -> q are exact.
double plate_deflection(const ClampedPlate& plate, double W, const Eigen::Vector2d& q,
                        const Eigen::Vector2d& s);

// The membrane pushed away from the cameras by a point load at q, W chosen by eq. 4.1 so that the
// load point sinks by `depth` (mm). With in_plane the top face also slides by (t/2) grad w
// (Kirchhoff kinematics: normals stay normal), which a 3-D estimator sees and a pure out-of-plane
// field would not. Empty for depth 0. Throws std::invalid_argument when q is not inside the disc.
DisplacementField point_load_field(const ClampedPlate& plate, double depth, const Eigen::Vector2d& q,
                                   bool in_plane);

}  // namespace beatsim::vision
