#include "fem/vision_driven.hpp"

#include <algorithm>
#include <stdexcept>

namespace beatsim::fem {
namespace {

Constraints make_constraints(const std::vector<int>& clamp, const std::vector<int>& tracked) {
  Constraints bc;
  bc.clamp(clamp);
  for (int n : tracked) {
    if (bc.contains(n))
      throw std::invalid_argument("vision-driven: tracked node " + std::to_string(n) +
                                  " is clamped or repeated");
    bc.prescribe(n, Eigen::Vector3d::Zero());
  }
  return bc;
}

}  // namespace

VisionDrivenSolver::VisionDrivenSolver(const mesh::TetMesh& mesh, const mesh::Material& material,
                                       const std::vector<int>& clamp, const std::vector<int>& tracked,
                                       VisionDrivenOptions options)
    : model_(mesh, material, make_constraints(clamp, tracked)), tracked_(tracked), options_(options) {
  if (tracked.empty()) throw std::invalid_argument("vision-driven: no tracked nodes");
  if (!(options.max_displacement > 0) || !(options.max_jump > 0))
    throw std::invalid_argument("vision-driven: max_displacement and max_jump must be positive");
  if (options.reanchor_frames < 1) throw std::invalid_argument("vision-driven: reanchor_frames must be >= 1");
  state_ = model_.make_state();
  for (int n : tracked_) slot_.push_back(model_.constrained_index(n));
  u_con_.setZero(static_cast<Eigen::Index>(model_.constrained_dofs().size()));
  u_try_ = u_con_;
  last_good_.setZero(static_cast<Eigen::Index>(tracked.size()), 3);
  candidate_ = previous_ = last_good_;
  const auto nI = static_cast<Eigen::Index>(model_.free_dofs().size());
  const auto nT = static_cast<Eigen::Index>(3 * tracked.size());
  const double bytes = (options.single_precision ? 4.0 : 8.0) * static_cast<double>(nI + u_con_.size()) *
                       static_cast<double>(nT);
  const bool superpose = options.method == FrameMethod::superposition ||
                         (options.method == FrameMethod::automatic &&
                          bytes <= options.max_superposition_bytes && bytes <= model_.factor_bytes());
  u_t_.setZero(nT);
  if (!superpose) return;
  Eigen::MatrixXd B(nI, nT), KCT(u_con_.size(), nT);
  for (Eigen::Index j = 0; j < nT; ++j) {
    const Eigen::Index c = 3 * slot_[static_cast<std::size_t>(j / 3)] + j % 3;
    B.col(j) = -model_.K_IC().col(c);
    KCT.col(j) = model_.K_CC().col(c);
  }
  U_ = model_.solve_free(B);
  R_ = KCT;
  R_.noalias() += model_.K_IC().transpose() * U_;
  if (options.single_precision) {
    Uf_ = U_.cast<float>();
    Rf_ = R_.cast<float>();
    U_.resize(0, 0);
    R_.resize(0, 0);
    u_tf_.setZero(nT);
    u_free_f_.setZero(nI);
    r_con_f_.setZero(u_con_.size());
  }
}

const VisionFrame& VisionDrivenSolver::frame(const Eigen::MatrixX3d& d,
                                             const std::vector<std::uint8_t>& valid) {
  const auto T = static_cast<Eigen::Index>(tracked_.size());
  result_.ok = false;
  result_.held = 0;
  result_.flag.clear();
  if (d.rows() != T) {
    result_.flag = "wrong number of tracked displacements";
    return result_;
  }
  if (!valid.empty() && valid.size() != tracked_.size()) {
    result_.flag = "wrong number of validity flags";
    return result_;
  }
  result_.reanchored = false;
  for (Eigen::Index k = 0; k < T; ++k) {
    Eigen::Vector3d v = d.row(k).transpose();
    const bool marked = valid.empty() || valid[static_cast<std::size_t>(k)];
    if (!marked || !v.allFinite()) {  // hold the last good value
      v = last_good_.row(k).transpose();
      ++result_.held;
      if (marked) {  // claimed valid but not finite: the tracker is broken
        result_.flag = "non-finite displacement at tracked node " +
                       std::to_string(tracked_[static_cast<std::size_t>(k)]);
        have_previous_ = false;
        run_ = 0;
        return result_;
      }
    }
    if (v.norm() > options_.max_displacement) {
      result_.flag = "displacement beyond max_displacement at tracked node " +
                     std::to_string(tracked_[static_cast<std::size_t>(k)]);
      have_previous_ = false;
      run_ = 0;
      return result_;
    }
    candidate_.row(k) = v.transpose();
  }
  // Jumps: against the last good frame, and whether this frame agrees with the one before.
  int jumped = -1;
  bool consistent = have_previous_;
  for (Eigen::Index k = 0; k < T; ++k) {
    if (have_good_ && jumped < 0 && (candidate_.row(k) - last_good_.row(k)).norm() > options_.max_jump)
      jumped = static_cast<int>(k);
    if (consistent && (candidate_.row(k) - previous_.row(k)).norm() > options_.max_jump) consistent = false;
  }
  previous_ = candidate_;
  have_previous_ = true;
  if (jumped < 0) {
    run_ = 0;
  } else {
    run_ = consistent ? run_ + 1 : 1;
    if (run_ < options_.reanchor_frames) {
      result_.flag = "jump beyond max_jump at tracked node " +
                     std::to_string(tracked_[static_cast<std::size_t>(jumped)]) + " (frame " +
                     std::to_string(run_) + " of " + std::to_string(options_.reanchor_frames) +
                     " to re-anchor)";
      return result_;
    }
    result_.reanchored = true;
    run_ = 0;
  }
  u_try_ = u_con_;
  for (Eigen::Index k = 0; k < T; ++k)
    u_try_.segment<3>(3 * slot_[static_cast<std::size_t>(k)]) = candidate_.row(k).transpose();
  if (uses_superposition()) {
    for (Eigen::Index k = 0; k < T; ++k)
      u_t_.segment<3>(3 * k) = u_try_.segment<3>(3 * slot_[static_cast<std::size_t>(k)]);
    if (Uf_.size() != 0) {  // reactions first (the force estimate), then the field
      u_tf_ = u_t_.cast<float>();
      r_con_f_.noalias() = Rf_ * u_tf_;
      state_.r_con = r_con_f_.cast<double>();
      u_free_f_.noalias() = Uf_ * u_tf_;
      state_.u_free = u_free_f_.cast<double>();
    } else {
      state_.r_con.noalias() = R_ * u_t_;
      state_.u_free.noalias() = U_ * u_t_;
    }
    if (!state_.u_free.allFinite() || !state_.r_con.allFinite()) {
      result_.flag = "non-finite superposition result";
      return result_;
    }
    const auto& fd = model_.free_dofs();
    const auto& cd = model_.constrained_dofs();
    for (std::size_t k = 0; k < fd.size(); ++k) state_.u(fd[k]) = state_.u_free(static_cast<Eigen::Index>(k));
    for (std::size_t k = 0; k < cd.size(); ++k) {
      state_.u(cd[k]) = u_try_(static_cast<Eigen::Index>(k));
      state_.reaction(cd[k]) = state_.r_con(static_cast<Eigen::Index>(k));
    }
    ++state_.sequence;
  } else {
    try {
      model_.solve(u_try_, state_);
    } catch (const std::exception& e) {
      result_.flag = e.what();
      return result_;
    }
  }
  u_con_ = u_try_;
  for (Eigen::Index k = 0; k < T; ++k)
    last_good_.row(k) = u_con_.segment<3>(3 * slot_[static_cast<std::size_t>(k)]).transpose();
  have_good_ = true;
  result_.total_force.setZero();
  for (int n : tracked_) result_.total_force += state_.reaction.segment<3>(3 * n);
  result_.ok = true;
  return result_;
}

}  // namespace beatsim::fem
