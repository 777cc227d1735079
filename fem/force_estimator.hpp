// fem/force_estimator.hpp
// The regularised force estimate: the normal nodal loads on the top face that best explain the
// tracked displacements through the compliance of the clamped membrane, instead of prescribing
// the noisy measurements (which turns noise into stiffness times noise).
//
// With G (3|T| by |R|) the displacement of the tracked nodes T under a unit load along -z at each
// candidate node of R (the compliance, by reciprocity 3|T| CHOLMOD solves), and d the measured
// displacements (invalid nodes weighted 0):
//  1. location: the single candidate j whose ridge fit W_j = g_j.d / (g_j.g_j + alpha_1) leaves the
//     smallest misfit |d - W_j g_j|^2 (alpha_1 = lambda max_j g_j.g_j keeps candidates that barely
//     move the dots, near the clamp, from fitting noise);
//  2. loads: Tikhonov least squares over the contact region (candidates within region_radius of
//     j): f = argmin |G_R f - d|^2 + alpha |f|^2, alpha = lambda trace(G_R^T G_R) / |R|;
//     total force = sum f, location = the f-weighted centroid of the region (positive part).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "fem/model.hpp"
#include "fem/roark.hpp"

namespace beatsim::fem {

struct ForceEstimatorOptions {
  double lambda = 1e-3;        // relative Tikhonov weight (see above)
  double region_radius = 3.0;  // mm, contact region around the located candidate
};

struct ForceEstimate {
  bool ok = false;
  double force = 0;                                    // N, total load along -z
  Eigen::Vector2d location = Eigen::Vector2d::Zero();  // mm, (x, y) of the load
  int node = -1;                                       // located candidate node
  double relative_misfit = 0;                          // |d - G f| / |d|
};

class ForceEstimator {
 public:
  // model: the clamped body without the tracked nodes constrained; tracked and candidates free in
  // it (std::invalid_argument otherwise).
  ForceEstimator(const FemModel& model, const std::vector<int>& tracked, const std::vector<int>& candidates,
                 ForceEstimatorOptions options = {});
  // d: #tracked by 3 (mm); valid: one flag per tracked node (empty = all). Non-finite entries of
  // valid nodes give ok = false.
  ForceEstimate estimate(const Eigen::MatrixX3d& d, const std::vector<std::uint8_t>& valid = {}) const;

  const Eigen::MatrixXd& compliance() const { return G_; }

 private:
  std::vector<int> tracked_, candidates_;
  Eigen::MatrixX2d positions_;  // candidate (x, y)
  Eigen::MatrixXd G_;
  ForceEstimatorOptions options_;
};

// Roark's force (paper eq. 4.2 inverted; eq. 4.1 when the load is at the dot) from the tracked
// deflection: the tracked node with the largest deflection along -z is the sample s, the load is
// at `load` (x, y). Returns 0 when no tracked node deflects.
double roark_force_from_tracks(const Eigen::MatrixX2d& tracked_xy, const Eigen::MatrixX3d& d,
                               const std::vector<std::uint8_t>& valid, const Eigen::Vector2d& load,
                               const Plate& plate);

}  // namespace beatsim::fem
