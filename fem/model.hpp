// fem/model.hpp
// The immutable model and the mutable workspace (after Pinocchio's Model / Data):
//   FemModel: mesh, material, stiffness K, the constrained node set and the CHOLMOD supernodal
//             Cholesky factor of K_II (the free-free block), built once per mesh and constraint set;
//   FemState: displacements and reaction forces of one frame, refreshed by FemModel::solve.
// A frame is a solve, never a factorisation: with the partition into free dofs I and
// constrained dofs C, u_I = K_II^-1 (f_I - K_IC u_C) and the reactions are r_C = K_CI u_I + K_CC u_C - f_C.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "fem/constraints.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::fem {

// Thrown when the constraints leave rigid-body modes (no or too few constrained nodes) or the
// factorisation finds K_II not positive definite.
class SingularStiffness : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// One frame's result. Sized by FemModel::make_state; solve writes into it without allocating.
struct FemState {
  Eigen::VectorXd u;           // 3N displacements (mm), node-major
  Eigen::VectorXd reaction;    // 3N forces (N) the constraints apply to the body; zero on free dofs
  std::uint64_t sequence = 0;  // number of successful solves into this state
  // Workspace (free / constrained dof vectors), kept here so a solve allocates nothing.
  Eigen::VectorXd rhs_free, u_free, u_con, r_con;
};

class FemModel {
 public:
  // Assembles K, partitions the dofs by the constraint set's nodes (values are ignored here: they
  // are per frame) and factorises K_II. Throws ElementError for bad elements, SingularStiffness
  // when rigid-body modes remain, std::invalid_argument for a bad constraint node.
  FemModel(mesh::TetMesh mesh, const mesh::Material& material, const Constraints& constraints);
  ~FemModel();
  FemModel(const FemModel&) = delete;
  FemModel& operator=(const FemModel&) = delete;
  FemModel(FemModel&&) noexcept;
  FemModel& operator=(FemModel&&) noexcept;

  const mesh::TetMesh& mesh() const { return mesh_; }
  const mesh::Material& material() const { return material_; }
  const Eigen::SparseMatrix<double>& stiffness() const { return K_; }
  int dof_count() const { return static_cast<int>(K_.rows()); }
  // Constrained node ids, ascending; prescribed values are stacked node-major in this order.
  const std::vector<int>& constrained_nodes() const { return constrained_nodes_; }
  const std::vector<int>& free_dofs() const { return free_dofs_; }
  const std::vector<int>& constrained_dofs() const { return con_dofs_; }
  // Position of a dof among the free dofs, or -1 when it is constrained.
  int free_index(int dof) const { return free_index_[static_cast<std::size_t>(dof)]; }
  // Position of a node among the constrained nodes, or -1 when it is free.
  int constrained_index(int node) const;

  FemState make_state() const;

  // One frame: prescribed displacements u_C (3 |constrained nodes|, node-major, in
  // constrained_nodes() order) and optional external nodal forces f (3N, N). No allocation after
  // the first call on a state. Throws std::invalid_argument for a wrong size or non-finite input,
  // leaving the state as it was.
  void solve(const Eigen::VectorXd& u_con, FemState& state) const;
  void solve(const Eigen::VectorXd& u_con, const Eigen::VectorXd& f, FemState& state) const;
  // Convenience: values from a Constraints with exactly the model's node set.
  void solve(const Constraints& values, FemState& state) const;

  // X = K_II^-1 B for a block of right-hand sides over the free dofs (#free by k). Allocates.
  Eigen::MatrixXd solve_free(const Eigen::MatrixXd& B) const;
  // Y = L^-1 P B with K_II = P^T L L^T P (the forward half of a solve), so that
  // B^T K_II^-1 B = Y^T Y: the Schur complement needs only this half (fem/condensation.cpp).
  Eigen::MatrixXd forward_solve_free(const Eigen::MatrixXd& B) const;
  // G = B^T K_II^-1 B (m by m) for a sparse B over the free dofs (#free by m), from the forward
  // half only: G = Y^T Y with Y = L^-1 P B, and each column's forward solve touches only the
  // supernodes on the elimination-tree reach of its nonzeros (Gilbert & Peierls 1988; Davis,
  // Direct Methods for Sparse Linear Systems, 2006, sec. 3.2), with dense kernels on the
  // supernodes shared by several columns. Exact, cost independent of the factor's size outside
  // the reach (fem/sparse_forward.cpp). Allocates.
  Eigen::MatrixXd inverse_quadratic_form(const Eigen::SparseMatrix<double>& B) const;
  // In-place single solve over the free dofs without allocation after the first call.
  void solve_free_inplace(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  // Blocks of K in the partition (free I, constrained C).
  const Eigen::SparseMatrix<double>& K_II() const { return KII_; }
  const Eigen::SparseMatrix<double>& K_IC() const { return KIC_; }
  const Eigen::SparseMatrix<double>& K_CC() const { return KCC_; }

  // Factor statistics: stored values of L (bytes, with indices) and its fill.
  double factor_bytes() const;
  double factor_nonzeros() const;

 private:
  struct Cholmod;
  mesh::TetMesh mesh_;
  mesh::Material material_;
  Eigen::SparseMatrix<double> K_, KII_, KIC_, KCC_;
  std::vector<int> constrained_nodes_, free_dofs_, con_dofs_, free_index_, con_node_index_;
  std::unique_ptr<Cholmod> chol_;
};

}  // namespace beatsim::fem
