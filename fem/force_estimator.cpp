#include "fem/force_estimator.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace beatsim::fem {

ForceEstimator::ForceEstimator(const FemModel& model, const std::vector<int>& tracked,
                               const std::vector<int>& candidates, ForceEstimatorOptions options)
    : tracked_(tracked), candidates_(candidates), options_(options) {
  if (tracked.empty() || candidates.empty())
    throw std::invalid_argument("force estimator: no tracked or candidate nodes");
  if (!(options.lambda > 0) || !(options.region_radius >= 0))
    throw std::invalid_argument("force estimator: lambda must be positive and region_radius non-negative");
  const auto nI = static_cast<Eigen::Index>(model.free_dofs().size());
  const auto m = static_cast<Eigen::Index>(3 * tracked.size());
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nI, m);
  for (std::size_t k = 0; k < tracked.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      const int f = model.free_index(3 * tracked[k] + i);
      if (f < 0)
        throw std::invalid_argument("force estimator: tracked node " + std::to_string(tracked[k]) +
                                    " is constrained");
      B(f, static_cast<Eigen::Index>(3 * k) + i) = 1;
    }
  const Eigen::MatrixXd X = model.solve_free(B);  // column i: field under a unit force on tracked dof i
  G_.resize(m, static_cast<Eigen::Index>(candidates.size()));
  positions_.resize(static_cast<Eigen::Index>(candidates.size()), 2);
  for (std::size_t j = 0; j < candidates.size(); ++j) {
    const int f = model.free_index(3 * candidates[j] + 2);
    if (f < 0)
      throw std::invalid_argument("force estimator: candidate node " + std::to_string(candidates[j]) +
                                  " is constrained");
    // Reciprocity: u_i under a unit -z load at j = -(u_{j,z} under a unit load on dof i).
    G_.col(static_cast<Eigen::Index>(j)) = -X.row(f).transpose();
    positions_.row(static_cast<Eigen::Index>(j)) = model.mesh().nodes.row(candidates[j]).head<2>();
  }
}

ForceEstimate ForceEstimator::estimate(const Eigen::MatrixX3d& d,
                                       const std::vector<std::uint8_t>& valid) const {
  ForceEstimate out;
  const auto T = static_cast<Eigen::Index>(tracked_.size());
  if (d.rows() != T || (!valid.empty() && valid.size() != tracked_.size())) return out;
  Eigen::VectorXd w(3 * T), y(3 * T);
  for (Eigen::Index k = 0; k < T; ++k) {
    const bool v = valid.empty() || valid[static_cast<std::size_t>(k)];
    if (v && !d.row(k).allFinite()) return out;
    w.segment<3>(3 * k).setConstant(v ? 1.0 : 0.0);
    y.segment<3>(3 * k) = v ? Eigen::Vector3d(d.row(k).transpose()) : Eigen::Vector3d::Zero();
  }
  const double yy = y.squaredNorm();
  if (!(yy > 0)) {  // no deflection: no load
    out.ok = true;
    return out;
  }
  const Eigen::MatrixXd Gw = w.asDiagonal() * G_;
  const Eigen::VectorXd gd = Gw.transpose() * y;
  const Eigen::VectorXd gg = Gw.colwise().squaredNorm().transpose();
  double ggmax = 0;
  for (Eigen::Index j = 0; j < gg.size(); ++j) ggmax = std::max(ggmax, gg(j));
  const double alpha1 = options_.lambda * ggmax;
  Eigen::Index best = -1;
  double best_misfit = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < G_.cols(); ++j) {
    const double W = gd(j) / (gg(j) + alpha1);
    const double misfit = yy - 2 * W * gd(j) + W * W * gg(j);
    if (misfit < best_misfit) {
      best_misfit = misfit;
      best = j;
    }
  }
  std::vector<Eigen::Index> region;
  for (Eigen::Index j = 0; j < G_.cols(); ++j)
    if ((positions_.row(j) - positions_.row(best)).norm() <= options_.region_radius) region.push_back(j);
  const auto r = static_cast<Eigen::Index>(region.size());
  Eigen::MatrixXd GR(3 * T, r);
  for (Eigen::Index k = 0; k < r; ++k) GR.col(k) = Gw.col(region[static_cast<std::size_t>(k)]);
  Eigen::MatrixXd N = GR.transpose() * GR;
  const double alpha = options_.lambda * N.trace() / static_cast<double>(r);
  N.diagonal().array() += alpha;
  const Eigen::VectorXd f = N.ldlt().solve(GR.transpose() * y);
  if (!f.allFinite()) return out;
  out.force = 0;
  for (Eigen::Index k = 0; k < f.size(); ++k) out.force += f(k);
  out.node = candidates_[static_cast<std::size_t>(best)];
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double wsum = 0;
  for (Eigen::Index k = 0; k < r; ++k)
    if (f(k) > 0) {
      c += f(k) * positions_.row(region[static_cast<std::size_t>(k)]).transpose();
      wsum += f(k);
    }
  out.location = wsum > 0 ? Eigen::Vector2d(c / wsum) : Eigen::Vector2d(positions_.row(best).transpose());
  out.relative_misfit = (GR * f - y).norm() / std::sqrt(yy);
  out.ok = true;
  return out;
}

double roark_force_from_tracks(const Eigen::MatrixX2d& tracked_xy, const Eigen::MatrixX3d& d,
                               const std::vector<std::uint8_t>& valid, const Eigen::Vector2d& load,
                               const Plate& plate) {
  Eigen::Index best = -1;
  double ymax = 0;
  for (Eigen::Index k = 0; k < d.rows(); ++k) {
    if (!valid.empty() && !valid[static_cast<std::size_t>(k)]) continue;
    const double y = -d(k, 2);
    if (std::isfinite(y) && y > ymax && tracked_xy.row(k).norm() < plate.radius * (1 - 1e-9)) {
      ymax = y;
      best = k;
    }
  }
  if (best < 0) return 0;
  Eigen::Vector2d q = load;
  if (q.norm() >= plate.radius) q *= 0.999 * plate.radius / q.norm();
  return roark_force_from_deflection(ymax, q, tracked_xy.row(best).transpose(), plate);
}

}  // namespace beatsim::fem
