#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "fem/force_estimator.hpp"
#include "fem/indenter.hpp"
#include "fem/surface.hpp"
#include "fem/vision_driven.hpp"
#include "tests/fem/test_meshes.hpp"

namespace beatsim::fem {
namespace {

const mesh::Material kRubber{27.2, 0.45};

TEST(ForceEstimator, RecoversForceAndLocationOfAPatchLoadBetweenDotsFromNoisyTracks) {
  // Truth: a finer disc mesh (other rings) under a 2 N pressure patch at (6, -4); the estimator runs
  // on a coarser mesh. The dots are nodes present in both: ring nodes at angle 0 / pi.
  const mesh::TetMesh fine = test::make_quadratic(test::disc_mesh(39, 1.6, 16, 2));
  const mesh::TetMesh coarse = test::make_quadratic(test::disc_mesh(39, 1.6, 8, 1));
  auto find = [](const mesh::TetMesh& m, const Eigen::Vector2d& p) {
    for (int n : m.node_sets.at("top"))
      if ((m.nodes.row(n).head<2>().transpose() - p).norm() < 1e-9) return n;
    return -1;
  };
  std::vector<Eigen::Vector2d> dots;
  for (int k = 0; k < 6; ++k)  // rings 2, 4, 6 of the coarse mesh at 6 angles (their vertices)
    for (int r = 1; r <= 3; ++r) {
      const double rad = 39.0 * 2 * r / 8, th = k * std::numbers::pi / 3;
      dots.emplace_back(rad * std::cos(th), rad * std::sin(th));
    }
  std::vector<int> tf, tc;
  for (const auto& p : dots) {
    tf.push_back(find(fine, p));
    tc.push_back(find(coarse, p));
    ASSERT_GE(tf.back(), 0);
    ASSERT_GE(tc.back(), 0);
  }
  const FemModel truth(fine, kRubber, Constraints{}.clamp(fine.node_sets.at("clamp")));
  FemState s = truth.make_state();
  const Eigen::Vector2d load(6, -4);
  truth.solve(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(truth.constrained_dofs().size())),
              pressure_patch_load(fine, fine.node_sets.at("top"), load, 2.5, 2.0, {0, 0, -1}), s);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.005);  // 5 um tracking noise
  Eigen::MatrixX3d d(static_cast<Eigen::Index>(dots.size()), 3);
  for (std::size_t k = 0; k < dots.size(); ++k)
    for (int i = 0; i < 3; ++i) d(static_cast<Eigen::Index>(k), i) = s.u(3 * tf[k] + i) + noise(rng);

  const FemModel model(coarse, kRubber, Constraints{}.clamp(coarse.node_sets.at("clamp")));
  std::vector<int> candidates;
  for (int n : coarse.node_sets.at("top"))
    if (coarse.nodes.row(n).head<2>().norm() < 36) candidates.push_back(n);
  const ForceEstimator est(model, tc, candidates);
  const ForceEstimate e = est.estimate(d);
  ASSERT_TRUE(e.ok);
  // The two discretisations differ by a few percent in bending stiffness (h = 4.9 vs 2.4 mm).
  EXPECT_NEAR(e.force, 2.0, 0.15);
  EXPECT_LT((e.location - load).norm(), 3.0) << e.location.transpose();
  EXPECT_LT(e.relative_misfit, 0.1);
  // Roark from the tracks at the located point: same order as the truth (thin plate vs 3-D).
  Eigen::MatrixX2d xy(static_cast<Eigen::Index>(dots.size()), 2);
  for (std::size_t k = 0; k < dots.size(); ++k) xy.row(static_cast<Eigen::Index>(k)) = dots[k].transpose();
  const double wr = roark_force_from_tracks(xy, d, {}, e.location, Plate{27.2, 0.45, 39, 1.6});
  EXPECT_GT(wr, 1.0);
  EXPECT_LT(wr, 4.0);
  // Non-finite input of a valid node is refused, an invalid one ignored.
  d(0, 0) = std::nan("");
  EXPECT_FALSE(est.estimate(d).ok);
  std::vector<std::uint8_t> valid(dots.size(), 1);
  valid[0] = 0;
  EXPECT_TRUE(est.estimate(d, valid).ok);
}

}  // namespace
}  // namespace beatsim::fem
