#include "fem/condensation.hpp"

#include <Eigen/Cholesky>

#include <stdexcept>
#include <string>

namespace beatsim::fem {

Eigen::MatrixXd condense(const FemModel& model, const std::vector<int>& nodes) {
  const auto m = static_cast<Eigen::Index>(3 * nodes.size());
  std::vector<int> cidx;  // positions of S's dofs among the constrained dofs
  for (int n : nodes) {
    const int k = model.constrained_index(n);
    if (k < 0)
      throw std::invalid_argument("condense: node " + std::to_string(n) + " is not constrained in the model");
    for (int i = 0; i < 3; ++i) cidx.push_back(3 * k + i);
  }
  const auto nI = static_cast<Eigen::Index>(model.free_dofs().size());
  Eigen::MatrixXd KIS(nI, m);
  Eigen::MatrixXd KSS(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    KIS.col(j) = model.K_IC().col(cidx[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < m; ++i)
      KSS(i, j) = model.K_CC().coeff(cidx[static_cast<std::size_t>(i)], cidx[static_cast<std::size_t>(j)]);
  }
  // K_SI K_II^-1 K_IS = Y^T Y with Y = L^-1 P K_IS: half the triangular work of full solves.
  const Eigen::MatrixXd Y = model.forward_solve_free(KIS);
  Eigen::MatrixXd Ks = KSS;
  Ks.noalias() -= Y.transpose() * Y;
  return 0.5 * (Ks + Ks.transpose());  // symmetric up to rounding
}

Eigen::MatrixXd compliance(const FemModel& model, const std::vector<int>& nodes) {
  const auto m = static_cast<Eigen::Index>(3 * nodes.size());
  std::vector<int> fidx;
  for (int n : nodes) {
    if (n < 0 || n >= model.mesh().node_count())
      throw std::invalid_argument("compliance: node " + std::to_string(n) + " outside the mesh");
    for (int i = 0; i < 3; ++i) {
      const int k = model.free_index(3 * n + i);
      if (k < 0)
        throw std::invalid_argument("compliance: node " + std::to_string(n) + " is constrained in the model");
      fidx.push_back(k);
    }
  }
  const auto nI = static_cast<Eigen::Index>(model.free_dofs().size());
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nI, m);
  for (Eigen::Index j = 0; j < m; ++j) B(fidx[static_cast<std::size_t>(j)], j) = 1;
  const Eigen::MatrixXd X = model.solve_free(B);
  Eigen::MatrixXd C(m, m);
  for (Eigen::Index i = 0; i < m; ++i) C.row(i) = X.row(fidx[static_cast<std::size_t>(i)]);
  return 0.5 * (C + C.transpose());
}

LocalModel make_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                            const Eigen::VectorXd& f, double time) {
  if (contact.empty() || contact.size() > static_cast<std::size_t>(LocalModel::kMaxNodes))
    throw std::invalid_argument("local model: need 1 to " + std::to_string(LocalModel::kMaxNodes) +
                                " contact nodes, got " + std::to_string(contact.size()));
  if (state.u.size() != model.dof_count())
    throw std::invalid_argument("local model: state does not belong to the model");
  if (f.size() != 0 && f.size() != model.dof_count())
    throw std::invalid_argument("local model: force vector has the wrong size");
  const Eigen::MatrixXd C = compliance(model, contact);
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("local model: contact compliance is not positive definite");
  const Eigen::MatrixXd K = llt.solve(Eigen::MatrixXd::Identity(C.rows(), C.cols()));
  if (!K.allFinite()) throw std::runtime_error("local model: non-finite condensed stiffness");
  LocalModel lm;
  lm.count = static_cast<int>(contact.size());
  const int n3 = 3 * lm.count;
  lm.stiffness.topLeftCorner(n3, n3) = 0.5 * (K + K.transpose());
  for (int k = 0; k < lm.count; ++k) {
    const int node = contact[static_cast<std::size_t>(k)];
    lm.nodes[static_cast<std::size_t>(k)] = node;
    lm.rest[static_cast<std::size_t>(k)] = model.mesh().nodes.row(node).transpose();
    lm.u0.segment<3>(3 * k) = state.u.segment<3>(3 * node);
    if (f.size() != 0) lm.f0.segment<3>(3 * k) = f.segment<3>(3 * node);
  }
  lm.time = time;
  lm.sequence = state.sequence;
  return lm;
}

}  // namespace beatsim::fem
