#include "fem/condensation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>

#include "fem/contact_condenser.hpp"
#include "fem/stiffness.hpp"
#include "tests/fem/test_meshes.hpp"

namespace beatsim::fem {
namespace {

const mesh::Material kRubber{27.2, 0.45};

TEST(Condensation, SchurComplementMatchesADenseReference) {
  const mesh::TetMesh m = test::box_mesh(2, 2, 2);
  const std::vector<int> S = {m.node_sets.at("zmax")[0], m.node_sets.at("zmax")[4],
                              m.node_sets.at("zmax")[8]};
  Constraints bc;
  bc.clamp(m.node_sets.at("zmin")).clamp(S);
  const FemModel model(m, kRubber, bc);
  const Eigen::MatrixXd Ks = condense(model, S);

  // Dense reference: partition K by hand and invert K_II densely (fine for a tiny mesh).
  const Eigen::MatrixXd K = Eigen::MatrixXd(assemble_stiffness(m, kRubber));
  std::vector<int> sd, id;
  std::vector<char> con(static_cast<std::size_t>(K.rows()), 0);
  for (int n : bc.node_ids())
    for (int i = 0; i < 3; ++i) con[static_cast<std::size_t>(3 * n + i)] = 1;
  for (int n : S)
    for (int i = 0; i < 3; ++i) sd.push_back(3 * n + i);
  for (int d = 0; d < K.rows(); ++d)
    if (!con[static_cast<std::size_t>(d)]) id.push_back(d);
  const Eigen::MatrixXd KSS = K(sd, sd), KSI = K(sd, id), KII = K(id, id);
  const Eigen::MatrixXd ref = KSS - KSI * KII.inverse() * KSI.transpose();
  EXPECT_LT((Ks - ref).norm(), 1e-10 * ref.norm());
  // And the compliance of S, seen from a model where S is free, is its inverse.
  const FemModel free_s(m, kRubber, Constraints{}.clamp(m.node_sets.at("zmin")));
  const Eigen::MatrixXd C = compliance(free_s, S);
  EXPECT_LT((C * Ks - Eigen::MatrixXd::Identity(9, 9)).norm(), 1e-8);
  EXPECT_THROW(condense(free_s, S), std::invalid_argument);
  EXPECT_THROW(compliance(model, S), std::invalid_argument);
}

// The exactness test: for random contact displacements the local model's force equals a
// full re-solve with the contact nodes prescribed, within 1e-8 relative.
TEST(LocalModel, ForceEqualsAFullResolveForRandomContactDisplacements) {
  const mesh::TetMesh m = test::make_quadratic(test::disc_mesh(39, 1.6, 5, 1));
  const auto& top = m.node_sets.at("top");
  std::mt19937 rng(7);
  // Tracked: a few top nodes with random measured displacements; contact: 5 other top nodes.
  std::vector<int> tracked, contact;
  for (int n : top) {
    const double r = m.nodes.row(n).head<2>().norm();
    if (r > 30) continue;
    if (tracked.size() < 8 && n % 7 == 0)
      tracked.push_back(n);
    else if (contact.size() < 5 && n % 11 == 3)
      contact.push_back(n);
  }
  ASSERT_EQ(contact.size(), 5u);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  Constraints bc;
  bc.clamp(m.node_sets.at("clamp"));
  for (int n : tracked) bc.prescribe(n, Eigen::Vector3d(U(rng), U(rng), U(rng)));
  const FemModel model(m, kRubber, bc);
  FemState s = model.make_state();
  model.solve(bc, s);
  const LocalModel lm = make_local_model(model, s, contact, {}, 1.5);
  EXPECT_EQ(lm.count, 5);
  EXPECT_EQ(lm.sequence, 1u);

  Constraints bc2 = bc;
  for (int n : contact) bc2.prescribe(n, Eigen::Vector3d::Zero());
  const FemModel full(m, kRubber, bc2);
  FemState s2 = full.make_state();
  for (int trial = 0; trial < 5; ++trial) {
    LocalModel::Vector uc = LocalModel::Vector::Zero(), fc;
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d v(U(rng), U(rng), U(rng));
      uc.segment<3>(3 * k) = v;
      bc2.prescribe(contact[static_cast<std::size_t>(k)], v);
    }
    full.solve(bc2, s2);
    lm.force(uc, fc);
    Eigen::VectorXd ref(15);
    for (int k = 0; k < 5; ++k)
      ref.segment<3>(3 * k) = s2.reaction.segment<3>(3 * contact[static_cast<std::size_t>(k)]);
    EXPECT_LT((fc.head(15) - ref).norm(), 1e-8 * ref.norm()) << "trial " << trial;
  }
  // At the free solution itself the contact force is f_c0 = 0 (no load on c).
  LocalModel::Vector f0;
  lm.force(lm.u0, f0);
  EXPECT_LT(f0.head(15).norm(), 1e-12);
}

TEST(LocalModel, RejectsTooManyOrConstrainedContactNodes) {
  const mesh::TetMesh m = test::disc_mesh(39, 1.6, 3, 1);
  const FemModel model(m, kRubber, Constraints{}.clamp(m.node_sets.at("clamp")));
  const FemState s = model.make_state();
  std::vector<int> many(13);
  for (int k = 0; k < 13; ++k) many[static_cast<std::size_t>(k)] = k;
  EXPECT_THROW(make_local_model(model, s, many), std::invalid_argument);
  EXPECT_THROW(make_local_model(model, s, {m.node_sets.at("clamp")[0]}), std::invalid_argument);
}

// The sparse right-hand-side forward solves (reach of each column only) against the dense
// multi-RHS forward solve over the whole factor, Y = L^-1 P B, G = Y^T Y: same numbers to 1e-8.
TEST(Condensation, SparseForwardSolvesMatchTheDenseForwardSolve) {
  const mesh::TetMesh m = test::make_quadratic(test::disc_mesh(39, 1.6, 5, 1));
  std::vector<int> S;
  for (int n : m.node_sets.at("top"))
    if (n % 9 == 0 && m.nodes.row(n).head<2>().norm() < 30) S.push_back(n);
  ASSERT_GE(S.size(), 10u);
  Constraints bc;
  bc.clamp(m.node_sets.at("clamp")).clamp(S);
  const FemModel model(m, kRubber, bc);
  std::vector<int> cidx;
  for (int n : S)
    for (int i = 0; i < 3; ++i) cidx.push_back(3 * model.constrained_index(n) + i);
  const auto k = static_cast<Eigen::Index>(cidx.size());
  Eigen::MatrixXd KIS(model.K_IC().rows(), k), KSS(k, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    KIS.col(j) = model.K_IC().col(cidx[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < k; ++i)
      KSS(i, j) = model.K_CC().coeff(cidx[static_cast<std::size_t>(i)], cidx[static_cast<std::size_t>(j)]);
  }
  const Eigen::MatrixXd Y = model.forward_solve_free(KIS);
  const Eigen::MatrixXd ref = KSS - Y.transpose() * Y;
  const Eigen::MatrixXd Ks = condense(model, S);
  EXPECT_LT((Ks - ref).norm(), 1e-8 * ref.norm());
  // A right-hand side whose reach is one column only still sees the same entries.
  const Eigen::SparseMatrix<double> one = KIS.leftCols(1).sparseView();
  const Eigen::MatrixXd g = model.inverse_quadratic_form(one);
  EXPECT_NEAR(g(0, 0), Y.col(0).squaredNorm(), 1e-10 * Y.col(0).squaredNorm());
  EXPECT_THROW(model.inverse_quadratic_form(Eigen::SparseMatrix<double>(3, 1)), std::invalid_argument);

  // Compliance by unit columns (an elimination-tree path each) against full dense solves.
  const FemModel clamped(m, kRubber, Constraints{}.clamp(m.node_sets.at("clamp")));
  const std::vector<int> c(S.begin(), S.begin() + 6);
  std::vector<int> fidx;
  for (int n : c)
    for (int i = 0; i < 3; ++i) fidx.push_back(clamped.free_index(3 * n + i));
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(clamped.K_II().rows(), 18);
  for (int j = 0; j < 18; ++j) E(fidx[static_cast<std::size_t>(j)], j) = 1;
  const Eigen::MatrixXd X = clamped.solve_free(E);
  const Eigen::MatrixXd Cref = E.transpose() * X;
  const Eigen::MatrixXd C = compliance(clamped, c);
  EXPECT_LT((C - Cref).norm(), 1e-8 * Cref.norm());
}

// The cache returns what make_local_model computes, for any order of the same set, and computes
// a set once.
TEST(ContactCondenser, EqualsMakeLocalModelAndCachesBySet) {
  const mesh::TetMesh m = test::make_quadratic(test::disc_mesh(39, 1.6, 5, 1));
  const FemModel model(m, kRubber, Constraints{}.clamp(m.node_sets.at("clamp")));
  std::vector<int> c, d;
  for (int n : m.node_sets.at("top")) {
    const double r = m.nodes.row(n).head<2>().norm();
    if (r < 8 && c.size() < 6)
      c.push_back(n);
    else if (r > 15 && r < 25 && d.size() < 4)
      d.push_back(n);
  }
  ASSERT_EQ(c.size(), 6u);
  ASSERT_EQ(d.size(), 4u);
  FemState s = model.make_state();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.dof_count());
  f(3 * c[0] + 2) = -0.3;
  model.solve(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.constrained_dofs().size())), f, s);
  ContactCondenser cc(model, 2);
  const LocalModel ref = make_local_model(model, s, c, f, 0.25);
  std::vector<int> shuffled = {c[3], c[0], c[5], c[1], c[4], c[2]};
  const LocalModel ref2 = make_local_model(model, s, shuffled, f, 0.25);
  const LocalModel a = cc.local_model(s, c, f, 0.25);
  const LocalModel b = cc.local_model(s, shuffled, f, 0.25);
  EXPECT_EQ(cc.misses(), 1u);
  EXPECT_EQ(cc.hits(), 1u);
  EXPECT_LT((a.stiffness - ref.stiffness).norm(), 1e-12 * ref.stiffness.norm());
  EXPECT_LT((b.stiffness - ref2.stiffness).norm(), 1e-12 * ref2.stiffness.norm());
  EXPECT_EQ(b.nodes, ref2.nodes);
  EXPECT_EQ((b.u0 - ref2.u0).norm(), 0.0);
  EXPECT_EQ((b.f0 - ref2.f0).norm(), 0.0);
  EXPECT_LT(ref.f0.norm(), 0.31);
  EXPECT_GT(ref.f0.norm(), 0.29);
  // Capacity 2: a third set evicts the least recently used one.
  cc.local_model(s, d);
  EXPECT_EQ(cc.misses(), 2u);
  cc.local_model(s, c);  // c is now more recent than d
  EXPECT_EQ(cc.misses(), 2u);
  cc.local_model(s, {c[0], c[1]});  // evicts d
  EXPECT_EQ(cc.misses(), 3u);
  cc.local_model(s, c);
  EXPECT_EQ(cc.misses(), 3u);
  cc.local_model(s, d);  // d was evicted
  EXPECT_EQ(cc.misses(), 4u);
  EXPECT_THROW(cc.local_model(s, {c[0], c[0]}), std::invalid_argument);
  EXPECT_THROW(ContactCondenser(model, 0), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::fem
