// The regularised force estimator against synthetic tracks that it did not produce: the truth is
// a finer TetGen mesh under a uniform pressure patch between dots, with tracking noise; the
// estimator runs on a coarser mesh of the same membrane, tracking the 31 dots.
#include <gtest/gtest.h>

#include <random>

#include "fem/force_estimator.hpp"
#include "fem/surface.hpp"
#include "mesh/membrane.hpp"
#include "mesh/scene.hpp"

namespace beatsim::fem {
namespace {

TEST(ForceEstimator, RecoversForceAndLocationOfAPatchLoadBetweenDotsFromNoisyTracks) {
  mesh::Scene scene = mesh::load_scene("membrane");
  const Eigen::Vector2d load(6, -4);  // between dots (grid 15 x 10 mm)
  const mesh::TetMesh fine = mesh::make_membrane_mesh(scene, {load});
  scene.mesh.edge_length = 4.5;
  const mesh::TetMesh coarse = mesh::make_membrane_mesh(scene, {Eigen::Vector2d::Zero()});
  const auto& df = fine.node_sets.at("dots");
  const auto& dc = coarse.node_sets.at("dots");
  ASSERT_EQ(df.size(), 31u);
  ASSERT_EQ(dc.size(), 31u);

  const FemModel truth(fine, scene.material, Constraints{}.clamp(fine.node_sets.at("clamp")));
  FemState s = truth.make_state();
  truth.solve(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(truth.constrained_dofs().size())),
              pressure_patch_load(fine, fine.node_sets.at("top"), load, 1.5, 2.0, {0, 0, -1}), s);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.005);  // 5 um tracking noise
  Eigen::MatrixX3d d(31, 3);
  Eigen::MatrixX2d xy(31, 2);
  for (int k = 0; k < 31; ++k) {
    for (int i = 0; i < 3; ++i) d(k, i) = s.u(3 * df[static_cast<std::size_t>(k)] + i) + noise(rng);
    xy.row(k) = fine.nodes.row(df[static_cast<std::size_t>(k)]).head<2>();
  }

  const FemModel model(coarse, scene.material, Constraints{}.clamp(coarse.node_sets.at("clamp")));
  std::vector<int> candidates;
  for (int n : coarse.node_sets.at("top"))
    if (coarse.nodes.row(n).head<2>().norm() < 36) candidates.push_back(n);
  const ForceEstimator est(model, dc, candidates);
  const ForceEstimate e = est.estimate(d);
  ASSERT_TRUE(e.ok);
  // The coarse (4.5 mm) mesh is a few percent stiffer in bending than the 3 mm truth mesh.
  EXPECT_NEAR(e.force, 2.0, 0.15);
  EXPECT_LT((e.location - load).norm(), 3.0) << e.location.transpose();
  EXPECT_LT(e.relative_misfit, 0.1);
  std::cout << "estimate " << e.force << " N at " << e.location.transpose() << ", misfit "
            << e.relative_misfit << "\n";
  // Roark at the located point from the most deflected dot: the same order as the truth.
  const double wr = roark_force_from_tracks(xy, d, {}, e.location, Plate{27.2, 0.45, 39, 1.6});
  std::cout << "roark " << wr << " N\n";
  EXPECT_GT(wr, 1.0);
  EXPECT_LT(wr, 4.0);
  // Non-finite input of a valid node is refused; an invalid one is ignored.
  d(0, 0) = std::nan("");
  EXPECT_FALSE(est.estimate(d).ok);
  std::vector<std::uint8_t> valid(31, 1);
  valid[0] = 0;
  EXPECT_TRUE(est.estimate(d, valid).ok);
}

}  // namespace
}  // namespace beatsim::fem
