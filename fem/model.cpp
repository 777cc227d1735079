#include "fem/model.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "fem/detail/cholmod.hpp"
#include "fem/stiffness.hpp"

namespace beatsim::fem {

namespace {

// A non-owning CHOLMOD view of an Eigen compressed column matrix (symmetric, lower part used).
cholmod_sparse view(Eigen::SparseMatrix<double>& A) {
  cholmod_sparse s{};
  s.nrow = static_cast<std::size_t>(A.rows());
  s.ncol = static_cast<std::size_t>(A.cols());
  s.nzmax = static_cast<std::size_t>(A.nonZeros());
  s.p = A.outerIndexPtr();
  s.i = A.innerIndexPtr();
  s.x = A.valuePtr();
  s.stype = -1;
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

cholmod_dense view(double* data, Eigen::Index rows, Eigen::Index cols) {
  cholmod_dense d{};
  d.nrow = static_cast<std::size_t>(rows);
  d.ncol = static_cast<std::size_t>(cols);
  d.nzmax = d.nrow * d.ncol;
  d.d = d.nrow;
  d.x = data;
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

// Connected components of the mesh (union-find over elements); every component needs three
// non-collinear constrained nodes, or rigid-body modes remain.
void check_anchoring(const mesh::TetMesh& mesh, const std::vector<int>& constrained) {
  std::vector<int> parent(static_cast<std::size_t>(mesh.node_count()));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (int e = 0; e < mesh.tet_count(); ++e)
    for (int a = 1; a < mesh.tets.cols(); ++a)
      parent[static_cast<std::size_t>(find(mesh.tets(e, a)))] = find(mesh.tets(e, 0));
  std::vector<std::vector<int>> by_root(static_cast<std::size_t>(mesh.node_count()));
  for (int n : constrained) by_root[static_cast<std::size_t>(find(n))].push_back(n);
  std::vector<char> used(static_cast<std::size_t>(mesh.node_count()), 0);
  for (int e = 0; e < mesh.tet_count(); ++e)
    for (int a = 0; a < mesh.tets.cols(); ++a) used[static_cast<std::size_t>(mesh.tets(e, a))] = 1;
  for (int n = 0; n < mesh.node_count(); ++n) {
    if (find(n) != n || !used[static_cast<std::size_t>(n)]) continue;
    const auto& c = by_root[static_cast<std::size_t>(n)];
    bool ok = c.size() >= 3;
    if (ok) {  // non-collinear: the centred positions span at least a plane
      Eigen::MatrixX3d P(static_cast<Eigen::Index>(c.size()), 3);
      for (std::size_t k = 0; k < c.size(); ++k) P.row(static_cast<Eigen::Index>(k)) = mesh.nodes.row(c[k]);
      P.rowwise() -= P.colwise().mean();
      const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixX3d>(P).singularValues();
      ok = sv(1) > 1e-9 * std::max(sv(0), 1e-300);
    }
    if (!ok)
      throw SingularStiffness("fem: the stiffness is singular: a mesh part (containing node " +
                              std::to_string(n) + ") has " + std::to_string(c.size()) +
                              " constrained nodes, not three non-collinear ones, so rigid-body modes remain");
  }
}

}  // namespace

FemModel::FemModel(mesh::TetMesh mesh, const mesh::Material& material, const Constraints& constraints)
    : mesh_(std::move(mesh)), material_(material), chol_(std::make_unique<Cholmod>()) {
  check_mesh(mesh_);
  constraints.check(mesh_.node_count());
  K_ = assemble_stiffness(mesh_, material_);
  constrained_nodes_ = constraints.node_ids();
  check_anchoring(mesh_, constrained_nodes_);

  const int ndof = dof_count();
  con_node_index_.assign(static_cast<std::size_t>(mesh_.node_count()), -1);
  std::vector<char> is_con(static_cast<std::size_t>(ndof), 0);
  for (std::size_t k = 0; k < constrained_nodes_.size(); ++k) {
    const int n = constrained_nodes_[k];
    con_node_index_[static_cast<std::size_t>(n)] = static_cast<int>(k);
    for (int i = 0; i < 3; ++i) is_con[static_cast<std::size_t>(3 * n + i)] = 1;
  }
  free_index_.assign(static_cast<std::size_t>(ndof), -1);
  std::vector<int> con_index(static_cast<std::size_t>(ndof), -1);
  for (int d = 0; d < ndof; ++d) {
    if (is_con[static_cast<std::size_t>(d)]) {
      con_index[static_cast<std::size_t>(d)] = static_cast<int>(con_dofs_.size());
      con_dofs_.push_back(d);
    } else {
      free_index_[static_cast<std::size_t>(d)] = static_cast<int>(free_dofs_.size());
      free_dofs_.push_back(d);
    }
  }
  // Partition K into its blocks.
  std::vector<Eigen::Triplet<double>> tII, tIC, tCC;
  tII.reserve(static_cast<std::size_t>(K_.nonZeros()));
  for (int col = 0; col < K_.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K_, col); it; ++it) {
      const auto r = static_cast<std::size_t>(it.row()), c = static_cast<std::size_t>(col);
      if (free_index_[r] >= 0 && free_index_[c] >= 0)
        tII.emplace_back(free_index_[r], free_index_[c], it.value());
      else if (free_index_[r] >= 0)
        tIC.emplace_back(free_index_[r], con_index[c], it.value());
      else if (free_index_[c] < 0)
        tCC.emplace_back(con_index[r], con_index[c], it.value());
    }
  const auto nI = static_cast<Eigen::Index>(free_dofs_.size()),
             nC = static_cast<Eigen::Index>(con_dofs_.size());
  KII_.resize(nI, nI);
  KII_.setFromTriplets(tII.begin(), tII.end());
  KIC_.resize(nI, nC);
  KIC_.setFromTriplets(tIC.begin(), tIC.end());
  KCC_.resize(nC, nC);
  KCC_.setFromTriplets(tCC.begin(), tCC.end());
  if (nI == 0) return;

  cholmod_sparse A = view(KII_);
  chol_->L = cholmod_analyze(&A, &chol_->common);
  if (!chol_->L)
    throw std::runtime_error("fem: CHOLMOD analysis failed (status " + std::to_string(chol_->common.status) +
                             ")");
  cholmod_factorize(&A, chol_->L, &chol_->common);
  const double rcond = cholmod_rcond(chol_->L, &chol_->common);
  if (chol_->common.status == CHOLMOD_NOT_POSDEF || !(rcond > 1e-12))
    throw SingularStiffness("fem: the stiffness K_II is singular or not positive definite (rcond " +
                            std::to_string(rcond) + "); check the constraints and the mesh");
}

FemModel::~FemModel() = default;
FemModel::FemModel(FemModel&&) noexcept = default;
FemModel& FemModel::operator=(FemModel&&) noexcept = default;

int FemModel::constrained_index(int node) const {
  if (node < 0 || node >= mesh_.node_count()) return -1;
  return con_node_index_[static_cast<std::size_t>(node)];
}

FemState FemModel::make_state() const {
  FemState s;
  s.u.setZero(dof_count());
  s.reaction.setZero(dof_count());
  s.rhs_free.setZero(static_cast<Eigen::Index>(free_dofs_.size()));
  s.u_free.setZero(static_cast<Eigen::Index>(free_dofs_.size()));
  s.u_con.setZero(static_cast<Eigen::Index>(con_dofs_.size()));
  s.r_con.setZero(static_cast<Eigen::Index>(con_dofs_.size()));
  return s;
}

void FemModel::solve_free_inplace(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  const auto nI = static_cast<Eigen::Index>(free_dofs_.size());
  if (b.size() != nI) throw std::invalid_argument("fem: right-hand side has the wrong size");
  x.resize(nI);
  if (nI == 0) return;
  std::lock_guard lock(chol_->mutex);
  cholmod_dense B = view(const_cast<double*>(b.data()), nI, 1);
  if (!cholmod_solve2(CHOLMOD_A, chol_->L, &B, nullptr, &chol_->X, nullptr, &chol_->Y, &chol_->E,
                      &chol_->common))
    throw std::runtime_error("fem: CHOLMOD solve failed");
  std::copy_n(static_cast<const double*>(chol_->X->x), nI, x.data());
}

Eigen::MatrixXd FemModel::solve_free(const Eigen::MatrixXd& Bm) const {
  const auto nI = static_cast<Eigen::Index>(free_dofs_.size());
  if (Bm.rows() != nI) throw std::invalid_argument("fem: right-hand side block has the wrong number of rows");
  Eigen::MatrixXd X(nI, Bm.cols());
  if (nI == 0 || Bm.cols() == 0) return X;
  std::lock_guard lock(chol_->mutex);
  cholmod_dense B = view(const_cast<double*>(Bm.data()), nI, Bm.cols());
  cholmod_dense* Xc = cholmod_solve(CHOLMOD_A, chol_->L, &B, &chol_->common);
  if (!Xc) throw std::runtime_error("fem: CHOLMOD solve failed");
  std::copy_n(static_cast<const double*>(Xc->x), nI * Bm.cols(), X.data());
  cholmod_free_dense(&Xc, &chol_->common);
  return X;
}

Eigen::MatrixXd FemModel::forward_solve_free(const Eigen::MatrixXd& Bm) const {
  const auto nI = static_cast<Eigen::Index>(free_dofs_.size());
  if (Bm.rows() != nI) throw std::invalid_argument("fem: right-hand side block has the wrong number of rows");
  Eigen::MatrixXd Y(nI, Bm.cols());
  if (nI == 0 || Bm.cols() == 0) return Y;
  std::lock_guard lock(chol_->mutex);
  if (!chol_->L->is_ll) throw std::runtime_error("fem: forward solve needs an LL' factor");
  cholmod_dense B = view(const_cast<double*>(Bm.data()), nI, Bm.cols());
  cholmod_dense* PB = cholmod_solve(CHOLMOD_P, chol_->L, &B, &chol_->common);
  cholmod_dense* Yc = PB ? cholmod_solve(CHOLMOD_L, chol_->L, PB, &chol_->common) : nullptr;
  cholmod_free_dense(&PB, &chol_->common);
  if (!Yc) throw std::runtime_error("fem: CHOLMOD forward solve failed");
  std::copy_n(static_cast<const double*>(Yc->x), nI * Bm.cols(), Y.data());
  cholmod_free_dense(&Yc, &chol_->common);
  return Y;
}

void FemModel::solve(const Eigen::VectorXd& u_con, FemState& state) const {
  solve(u_con, Eigen::VectorXd(), state);
}

void FemModel::solve(const Eigen::VectorXd& u_con, const Eigen::VectorXd& f, FemState& state) const {
  const auto nC = static_cast<Eigen::Index>(con_dofs_.size());
  if (u_con.size() != nC)
    throw std::invalid_argument("fem: " + std::to_string(u_con.size()) + " prescribed values for " +
                                std::to_string(nC) + " constrained dofs");
  if (!u_con.allFinite()) throw std::invalid_argument("fem: non-finite prescribed displacement");
  const bool has_f = f.size() != 0;
  if (has_f && f.size() != dof_count())
    throw std::invalid_argument("fem: external force vector has the wrong size");
  if (has_f && !f.allFinite()) throw std::invalid_argument("fem: non-finite external force");
  if (state.u.size() != dof_count() || state.u_free.size() != static_cast<Eigen::Index>(free_dofs_.size()))
    state = make_state();

  // rhs = f_I - K_IC u_C
  state.rhs_free.setZero();
  state.rhs_free.noalias() -= KIC_ * u_con;
  if (has_f)
    for (std::size_t k = 0; k < free_dofs_.size(); ++k)
      state.rhs_free(static_cast<Eigen::Index>(k)) += f(free_dofs_[k]);
  solve_free_inplace(state.rhs_free, state.u_free);
  // r_C = K_CI u_I + K_CC u_C - f_C
  state.r_con.noalias() = KIC_.transpose() * state.u_free;
  state.r_con.noalias() += KCC_ * u_con;
  if (has_f)
    for (std::size_t k = 0; k < con_dofs_.size(); ++k)
      state.r_con(static_cast<Eigen::Index>(k)) -= f(con_dofs_[k]);
  if (!state.u_free.allFinite() || !state.r_con.allFinite())
    throw std::runtime_error("fem: the solve produced non-finite values");
  for (std::size_t k = 0; k < free_dofs_.size(); ++k) {
    state.u(free_dofs_[k]) = state.u_free(static_cast<Eigen::Index>(k));
    state.reaction(free_dofs_[k]) = 0;
  }
  for (std::size_t k = 0; k < con_dofs_.size(); ++k) {
    state.u(con_dofs_[k]) = u_con(static_cast<Eigen::Index>(k));
    state.reaction(con_dofs_[k]) = state.r_con(static_cast<Eigen::Index>(k));
  }
  ++state.sequence;
}

void FemModel::solve(const Constraints& values, FemState& state) const {
  if (values.node_ids() != constrained_nodes_)
    throw std::invalid_argument(
        "fem: the constraints' node set differs from the one the model was factorised for");
  solve(values.values(), state);
}

double FemModel::factor_nonzeros() const {
  if (!chol_->L) return 0;
  return chol_->L->is_super ? static_cast<double>(chol_->L->xsize) : static_cast<double>(chol_->L->nzmax);
}

double FemModel::factor_bytes() const {
  if (!chol_->L) return 0;
  // values (8 bytes) plus row indices per supernode column pattern (4 bytes).
  const double idx = chol_->L->is_super ? static_cast<double>(chol_->L->ssize) : factor_nonzeros();
  return 8.0 * factor_nonzeros() + 4.0 * idx;
}

}  // namespace beatsim::fem
