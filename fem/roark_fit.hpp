// fem/roark_fit.hpp
// Roark fitted to all tracked dots: the closed-form twin of the regularised FEM estimator
// (fem/force_estimator.hpp). The paper inverts eq. 4.1 at one node; here the load W and its
// position q = (x0, y0) are the least-squares fit of paper eq. 4.2 (Roark, clamped circular plate,
// eccentric point load) to the deflections of every valid dot:
//   min_{W, q}  sum_k (y_k - W g(q, s_k))^2,   g(q, s) = eq. 4.2 for a unit load at q, seen at s.
// W enters linearly, so for each q it is the closed-form W(q) = g.y / g.g (variable projection);
// q is found by Levenberg-Marquardt on the projected residual (Golub & Pereyra 1973), started
// from the best of a coarse grid over the disc and the valid dots (the most deflected among them),
// so a local minimum between dots does not capture it.
//
// Sign convention as fem/roark.hpp: deflections positive along the load (-z). Units: mm, N, MPa.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "fem/roark.hpp"

namespace beatsim::fem {

struct RoarkFitOptions {
  int max_iterations = 50;
  double tolerance = 1e-6;      // mm: stop when a step moves the load by less than this
  double start_grid = 3.0;      // mm, spacing of the starting grid over the disc
  double rim_margin = 0.5;      // mm: the load stays at r <= radius - rim_margin
  int min_dots = 4;             // fewer valid dots: no fit (3 unknowns)
  double hull_tolerance = 0.5;  // mm: a load this far outside the dots' convex hull still counts as inside
};

struct RoarkFit {
  bool ok = false;  // converged, enough dots, load inside the dots' hull, positive load
  bool converged = false;
  bool inside_hull = false;
  double force = 0;                                    // W, N along the deflection
  Eigen::Vector2d location = Eigen::Vector2d::Zero();  // q, mm
  double rms_residual_mm = 0;                          // sqrt(mean_k (y_k - W g_k)^2) over the used dots
  double relative_misfit = 0;                          // |y - W g| / |y|
  int used_dots = 0;
  int iterations = 0;
  std::string flag;  // empty when ok; otherwise why not
};

// dots_xy: #K by 2 rest positions (mm); deflection: #K (mm, along the load); valid: #K flags
// (empty = all). Dots flagged invalid, with a non-finite deflection or on/outside the rim are not
// used. Throws std::invalid_argument when the sizes differ.
RoarkFit fit_roark(const Eigen::MatrixX2d& dots_xy, const Eigen::VectorXd& deflection,
                   const std::vector<std::uint8_t>& valid, const Plate& plate,
                   const RoarkFitOptions& options = {});

// The same from tracked displacements d (#K by 3, mm, world axes, the load along -z): the
// deflection of dot k is -d(k, 2), as in roark_force_from_tracks.
RoarkFit fit_roark_to_tracks(const Eigen::MatrixX2d& tracked_xy, const Eigen::MatrixX3d& d,
                             const std::vector<std::uint8_t>& valid, const Plate& plate,
                             const RoarkFitOptions& options = {});

// Whether p lies inside the convex hull of `points` (#K by 2), or within `tolerance` (mm) of it.
bool inside_convex_hull(const Eigen::MatrixX2d& points, const Eigen::Vector2d& p, double tolerance = 0);

}  // namespace beatsim::fem
