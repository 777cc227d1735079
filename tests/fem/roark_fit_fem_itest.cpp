// The fitted Roark estimate against deflections it did not make: fem::FemModel (quadratic tets,
// 3-D linear elasticity) of the paper's membrane under a 2 N pressure patch of the tip's radius,
// with 5 um tracking noise on the 31 dots. Thin-plate (Kirchhoff) theory and the 3-D solid differ
// (shear, the thickness), so this measures the model error of the closed form, not round-off.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "fem/force_estimator.hpp"
#include "fem/model.hpp"
#include "fem/roark_fit.hpp"
#include "fem/surface.hpp"
#include "mesh/membrane.hpp"
#include "mesh/scene.hpp"

namespace beatsim::fem {
namespace {

class RoarkFitOnFem : public ::testing::TestWithParam<Eigen::Vector2d> {};

TEST_P(RoarkFitOnFem, FitsForceAndLocationOfAnFemPatchLoad) {
  const mesh::Scene scene = mesh::load_scene("membrane");
  const Eigen::Vector2d load = GetParam();
  constexpr double kForce = 2.0;  // N
  const mesh::TetMesh m = mesh::make_membrane_mesh(scene, {load});
  const auto& dots = m.node_sets.at("dots");
  const FemModel truth(m, scene.material, Constraints{}.clamp(m.node_sets.at("clamp")));
  FemState s = truth.make_state();
  truth.solve(
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(truth.constrained_dofs().size())),
      pressure_patch_load(m, m.node_sets.at("top"), load, scene.mesh.indenter_radius, kForce, {0, 0, -1}), s);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.005);
  const auto n = static_cast<Eigen::Index>(dots.size());
  Eigen::MatrixX3d d(n, 3);
  Eigen::MatrixX2d xy(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) {
    const int node = dots[std::size_t(k)];
    for (int i = 0; i < 3; ++i) d(k, i) = s.u(3 * node + i) + noise(rng);
    xy.row(k) = m.nodes.row(node).head<2>();
  }
  const Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius, scene.membrane.thickness};
  const RoarkFit f = fit_roark_to_tracks(xy, d, {}, plate);
  ASSERT_TRUE(f.ok) << f.flag;
  const double single_true = roark_force_from_tracks(xy, d, {}, load, plate);
  const double single_fitted = roark_force_from_tracks(xy, d, {}, f.location, plate);
  std::printf(
      "FEM patch load %.1f N at (%.1f, %.1f): fitted Roark %.4f N (%+.2f %%) at (%.3f, %.3f), %.3f mm off, "
      "misfit %.3f, %d iterations; single-node Roark at the true load %.4f N (%+.2f %%), at the fitted "
      "load %.4f N (%+.2f %%)\n",
      kForce, load.x(), load.y(), f.force, 100 * (f.force / kForce - 1), f.location.x(), f.location.y(),
      (f.location - load).norm(), f.relative_misfit, f.iterations, single_true,
      100 * (single_true / kForce - 1), single_fitted, 100 * (single_fitted / kForce - 1));
  // Bounds from the measured model error (printed above) with margin: the 3-D solid is a few
  // percent more compliant than the thin plate of the same D.
  EXPECT_NEAR(f.force, kForce, 0.10 * kForce);
  EXPECT_LT((f.location - load).norm(), 1.5);
  EXPECT_LT(f.relative_misfit, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Loads, RoarkFitOnFem,
                         ::testing::Values(Eigen::Vector2d(0, 0), Eigen::Vector2d(15, 10),
                                           Eigen::Vector2d(6, -4), Eigen::Vector2d(-20, 13)));

}  // namespace
}  // namespace beatsim::fem
