// fem/vision_driven.hpp
// The vision-driven driver: the tracked nodes' measured 3-D displacements become Dirichlet
// conditions (with the clamped set held at zero); one CHOLMOD solve per frame returns the full
// displacement field and the reaction at every tracked node, the FEM's force estimate (total and
// per node). Frames with non-finite or absurd input (a displacement beyond a bound, or a jump from
// the last good frame beyond a bound) are flagged and the last good state is kept; a tracked node
// marked invalid holds its last good displacement. A jump that persists (reanchor_frames frames
// that agree with each other) is believed and becomes the new last good state.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "fem/model.hpp"

namespace beatsim::fem {

// How a frame is computed. With a fixed tracked set the response is linear in the tracked
// displacements u_T, so it can be precomputed once (superposition of unit responses, as Cotin et
// al. did): u_I = U u_T with U = -K_II^-1 K_IT (3|T| solves), and the constrained reactions
// r_C = R u_T with R = K_CI U + K_CT. A frame is then two dense products instead of two sparse
// triangular solves; it is exact (same linear model) and faster while U is not much larger than
// the factor (tests/bench/fem_bench.cpp measures both).
enum class FrameMethod { automatic, sparse_solve, superposition };

struct VisionDrivenOptions {
  double max_displacement = 20.0;  // mm, |d| of any tracked node beyond this flags the frame
  double max_jump = 5.0;           // mm, |d - d_last_good| of any node beyond this flags the frame
  // A jump is a discontinuity, one frame far from the last good one. When the track stays at the
  // new place (this many consecutive jumped frames, each within max_jump of the frame before),
  // the new place is believed: that frame is accepted and becomes the last good state
  // (re-anchoring). Must be >= 1; 1 accepts every jump at once (no jump flag).
  int reanchor_frames = 3;
  FrameMethod method = FrameMethod::automatic;  // automatic: superposition when U fits in
  double max_superposition_bytes = 512e6;       // this many bytes and is no larger than the factor
  // Superposition with U and R stored in float: the product is memory-bound, so half the bytes is
  // half the time (default membrane: 1.1 ms instead of 2.5 ms CPU). Each stored entry rounds by at
  // most 2^-24 (6e-8) relative and the products accumulate in float over 3|T| terms: a frame
  // differs from the double solve by 1e-7 (field) and 2e-7 (force) relative there, bounded by
  // tests/fem/drivers_test.cpp, five orders below the tracking noise (0.015 mm on ~1 mm). The
  // reactions (the force estimate) are computed before the field. false: double storage.
  bool single_precision = true;
};

struct VisionFrame {
  bool ok = false;          // false: flagged, the state is the last good one
  std::string flag;         // why it was flagged (empty when ok)
  int held = 0;             // invalid nodes that held their last good displacement
  bool reanchored = false;  // accepted after reanchor_frames consistent frames that had jumped
  Eigen::Vector3d total_force = Eigen::Vector3d::Zero();  // N, sum of the tracked nodes' reactions
};

class VisionDrivenSolver {
 public:
  // Factorises once for clamp + tracked (throws like FemModel; std::invalid_argument when a
  // tracked node is also clamped or repeated).
  VisionDrivenSolver(const mesh::TetMesh& mesh, const mesh::Material& material, const std::vector<int>& clamp,
                     const std::vector<int>& tracked, VisionDrivenOptions options = {});

  // One frame: d is #tracked by 3 (mm, in the tracked order given to the constructor), valid
  // one flag per tracked node (empty = all valid). Allocates nothing on the good path.
  const VisionFrame& frame(const Eigen::MatrixX3d& d, const std::vector<std::uint8_t>& valid = {});

  const FemModel& model() const { return model_; }
  bool uses_superposition() const { return U_.size() != 0 || Uf_.size() != 0; }
  const FemState& state() const { return state_; }  // last good state
  const std::vector<int>& tracked() const { return tracked_; }
  // Reaction (N) at tracked node k in the last good state: the force that holds it at its
  // measured displacement.
  Eigen::Vector3d reaction(int k) const {
    return state_.reaction.segment<3>(3 * tracked_[static_cast<std::size_t>(k)]);
  }

 private:
  FemModel model_;
  FemState state_;
  std::vector<int> tracked_;
  std::vector<int> slot_;  // tracked k -> position among the model's constrained nodes
  VisionDrivenOptions options_;
  Eigen::VectorXd u_con_, u_try_;
  Eigen::MatrixXd U_, R_;    // superposition: free-dof and constrained-dof unit responses
  Eigen::MatrixXf Uf_, Rf_;  // the same in float (options.single_precision)
  Eigen::VectorXd u_t_;      // tracked displacements stacked (3|T|)
  Eigen::VectorXf u_tf_, u_free_f_, r_con_f_;
  Eigen::MatrixX3d last_good_, candidate_, previous_;  // last accepted, this and the last input
  bool have_good_ = false, have_previous_ = false;
  int run_ = 0;  // consecutive jumped frames, each consistent with the one before
  VisionFrame result_;
};

}  // namespace beatsim::fem
