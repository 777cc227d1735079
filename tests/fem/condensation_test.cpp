#include "fem/condensation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>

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

}  // namespace
}  // namespace beatsim::fem
