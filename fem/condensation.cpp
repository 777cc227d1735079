#include "fem/condensation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>

#include <stdexcept>
#include <string>

#include "fem/detail/local_model_fill.hpp"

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
  std::vector<Eigen::Triplet<double>> t;
  Eigen::MatrixXd KSS(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    const int cj = cidx[static_cast<std::size_t>(j)];
    for (Eigen::SparseMatrix<double>::InnerIterator it(model.K_IC(), cj); it; ++it)
      t.emplace_back(it.row(), j, it.value());
    for (Eigen::Index i = 0; i < m; ++i)
      KSS(i, j) = model.K_CC().coeff(cidx[static_cast<std::size_t>(i)], cj);
  }
  Eigen::SparseMatrix<double> KIS(nI, m);
  KIS.setFromTriplets(t.begin(), t.end());
  // K_SI K_II^-1 K_IS = Y^T Y with Y = L^-1 P K_IS, by sparse forward solves over the reach of
  // each column (a node's neighbours), not the whole factor.
  Eigen::MatrixXd Ks = KSS - model.inverse_quadratic_form(KIS);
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
  // C_cc = E^T K_II^-1 E for the unit columns E of c's free dofs: the reach of a unit column is
  // one path up the elimination tree.
  Eigen::SparseMatrix<double> E(static_cast<Eigen::Index>(model.free_dofs().size()), m);
  E.reserve(Eigen::VectorXi::Ones(m));
  for (Eigen::Index j = 0; j < m; ++j) E.insert(fidx[static_cast<std::size_t>(j)], j) = 1;
  const Eigen::MatrixXd C = model.inverse_quadratic_form(E);
  return 0.5 * (C + C.transpose());
}

Eigen::MatrixXd contact_stiffness(const FemModel& model, const std::vector<int>& contact) {
  const Eigen::MatrixXd C = compliance(model, contact);
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("local model: contact compliance is not positive definite");
  const Eigen::MatrixXd K = llt.solve(Eigen::MatrixXd::Identity(C.rows(), C.cols()));
  if (!K.allFinite()) throw std::runtime_error("local model: non-finite condensed stiffness");
  return 0.5 * (K + K.transpose());
}

namespace detail {

void check_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                       const Eigen::VectorXd& f) {
  if (contact.empty() || contact.size() > static_cast<std::size_t>(LocalModel::kMaxNodes))
    throw std::invalid_argument("local model: need 1 to " + std::to_string(LocalModel::kMaxNodes) +
                                " contact nodes, got " + std::to_string(contact.size()));
  if (state.u.size() != model.dof_count())
    throw std::invalid_argument("local model: state does not belong to the model");
  if (f.size() != 0 && f.size() != model.dof_count())
    throw std::invalid_argument("local model: force vector has the wrong size");
}

void fill_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                      const Eigen::VectorXd& f, double time, LocalModel& lm) {
  lm.count = static_cast<int>(contact.size());
  lm.u0.setZero();
  lm.f0.setZero();
  for (int k = 0; k < lm.count; ++k) {
    const int node = contact[static_cast<std::size_t>(k)];
    lm.nodes[static_cast<std::size_t>(k)] = node;
    lm.rest[static_cast<std::size_t>(k)] = model.mesh().nodes.row(node).transpose();
    lm.u0.segment<3>(3 * k) = state.u.segment<3>(3 * node);
    if (f.size() != 0) lm.f0.segment<3>(3 * k) = f.segment<3>(3 * node);
  }
  lm.time = time;
  lm.sequence = state.sequence;
}

}  // namespace detail

LocalModel make_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                            const Eigen::VectorXd& f, double time) {
  detail::check_local_model(model, state, contact, f);
  LocalModel lm;
  const int n3 = 3 * static_cast<int>(contact.size());
  lm.stiffness.topLeftCorner(n3, n3) = contact_stiffness(model, contact);
  detail::fill_local_model(model, state, contact, f, time, lm);
  return lm;
}

}  // namespace beatsim::fem
