// FemModel::inverse_quadratic_form: B^T K_II^-1 B by sparse right-hand-side forward solves on
// CHOLMOD's supernodal factor K_II = P^T L L^T P.
//
// Column j of Y = L^-1 P B is nonzero only on the rows of the supernodes that are ancestors (in
// the supernodal elimination tree) of the supernodes holding the nonzeros of P B(:, j): the reach
// of its pattern. So the columns "active" at supernode s are those whose reach contains s, and s
// needs only them: a dense triangular solve with its diagonal block and a product with its
// off-diagonal block, scattered into the rows of its ancestors (where the same columns are
// active, since a reach is closed upwards). G = sum over supernodes of Y_s^T Y_s, so Y is never
// stored beyond the rows of the union of the reaches.
#include <Eigen/Dense>

#include <stdexcept>
#include <string>

#include "fem/detail/cholmod.hpp"
#include "fem/model.hpp"

namespace beatsim::fem {

Eigen::MatrixXd FemModel::inverse_quadratic_form(const Eigen::SparseMatrix<double>& B) const {
  const auto nI = static_cast<Eigen::Index>(free_dofs_.size());
  if (B.rows() != nI)
    throw std::invalid_argument("fem: sparse right-hand side has " + std::to_string(B.rows()) +
                                " rows, not " + std::to_string(nI) + " free dofs");
  const Eigen::Index m = B.cols();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, m);
  if (nI == 0 || m == 0) return G;
  std::lock_guard lock(chol_->mutex);
  const cholmod_factor& L = *chol_->L;
  if (!L.is_super || !L.is_ll || L.itype != CHOLMOD_INT || L.xtype != CHOLMOD_REAL)
    throw std::runtime_error("fem: sparse forward solve needs a real supernodal LL' factor");
  const int ns = static_cast<int>(L.nsuper);
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* px = static_cast<const int*>(L.px);
  const int* Ls = static_cast<const int*>(L.s);
  const double* Lx = static_cast<const double*>(L.x);
  auto& c = *chol_;
  if (c.parent.empty()) {  // the supernodal tree, once per factor
    const int* perm = static_cast<const int*>(L.Perm);
    c.pinv.assign(static_cast<std::size_t>(nI), 0);
    for (int k = 0; k < static_cast<int>(nI); ++k) c.pinv[static_cast<std::size_t>(perm[k])] = k;
    c.col_super.assign(static_cast<std::size_t>(nI), 0);
    for (int s = 0; s < ns; ++s)
      for (int k = super[s]; k < super[s + 1]; ++k) c.col_super[static_cast<std::size_t>(k)] = s;
    c.parent.assign(static_cast<std::size_t>(ns), -1);
    for (int s = 0; s < ns; ++s) {
      const int nscol = super[s + 1] - super[s];
      if (pi[s + 1] - pi[s] > nscol)
        c.parent[static_cast<std::size_t>(s)] = c.col_super[static_cast<std::size_t>(Ls[pi[s] + nscol])];
    }
  }
  const auto us = [](int i) { return static_cast<std::size_t>(i); };

  // Reach: for each supernode, the ascending list of its active columns (CSR: act_p, act).
  std::vector<int> stamp(us(ns), -1), act_p(us(ns) + 1, 0);
  auto walk = [&](auto&& visit) {
    std::fill(stamp.begin(), stamp.end(), -1);
    for (int j = 0; j < static_cast<int>(m); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(B, j); it; ++it)
        for (int s = c.col_super[us(c.pinv[us(static_cast<int>(it.row()))])]; s >= 0 && stamp[us(s)] != j;
             s = c.parent[us(s)]) {
          stamp[us(s)] = j;
          visit(s, j);
        }
  };
  walk([&](int s, int) { ++act_p[us(s) + 1]; });
  for (int s = 0; s < ns; ++s) act_p[us(s) + 1] += act_p[us(s)];
  std::vector<int> act(us(act_p[us(ns)])), fill(act_p.begin(), act_p.end() - 1);
  walk([&](int s, int j) { act[us(fill[us(s)]++)] = j; });

  // Rows of Y kept: those of the supernodes in the union of the reaches, compressed.
  std::vector<int> row0(us(ns), -1);
  int rows = 0;
  for (int s = 0; s < ns; ++s)
    if (act_p[us(s) + 1] > act_p[us(s)]) {
      row0[us(s)] = rows;
      rows += super[s + 1] - super[s];
    }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor Y = RowMajor::Zero(rows, m);
  auto yrow = [&](int k) { return row0[us(c.col_super[us(k)])] + k - super[c.col_super[us(k)]]; };
  for (int j = 0; j < static_cast<int>(m); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(B, j); it; ++it)
      Y(yrow(c.pinv[us(static_cast<int>(it.row()))]), j) += it.value();

  Eigen::MatrixXd T, W;
  using Block = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  for (int s = 0; s < ns; ++s) {
    const int a = act_p[us(s) + 1] - act_p[us(s)];
    if (a == 0) continue;
    const int* cols = act.data() + act_p[us(s)];
    const int nscol = super[s + 1] - super[s], nsrow = pi[s + 1] - pi[s], r0 = row0[us(s)];
    T.resize(nscol, a);
    for (int i = 0; i < nscol; ++i)
      for (int q = 0; q < a; ++q) T(i, q) = Y(r0 + i, cols[q]);
    const Block L11(Lx + px[s], nscol, nscol, Eigen::OuterStride<>(nsrow));
    L11.triangularView<Eigen::Lower>().solveInPlace(T);
    W.noalias() = T.transpose() * T;
    for (int q = 0; q < a; ++q)
      for (int p = 0; p < a; ++p) G(cols[p], cols[q]) += W(p, q);
    if (nsrow == nscol) continue;
    const Block L21(Lx + px[s] + nscol, nsrow - nscol, nscol, Eigen::OuterStride<>(nsrow));
    W.noalias() = L21 * T;
    for (int i = 0; i < nsrow - nscol; ++i) {
      double* y = Y.row(yrow(Ls[pi[s] + nscol + i])).data();
      for (int q = 0; q < a; ++q) y[cols[q]] -= W(i, q);
    }
  }
  return G;
}

}  // namespace beatsim::fem
