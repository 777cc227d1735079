// The converged FEM against the Roark oracle: deflection under the load centre within
// 2 % of eq. 4.1 for p = 0, 10, 20 mm (uniform pressure on a 1.5 mm tip patch, 10-node elements),
// and the profile within 2 % of eq. 4.2's maximum farther than 3 t from the load.
#include <gtest/gtest.h>

#include <iostream>

#include "fem/study.hpp"
#include "mesh/scene.hpp"

namespace beatsim::fem {
namespace {

class RoarkValidation : public ::testing::TestWithParam<double> {};

TEST_P(RoarkValidation, ConvergedDeflectionAndProfileWithinTwoPercent) {
  mesh::Scene scene = mesh::load_scene("membrane");
  scene.mesh.order = 2;
  scene.mesh.refine = 1;  // 1.5 mm edges: 3 mm ones are still 2-3 % too stiff (convergence table)
  const StudyPoint s = indentation_study(scene, GetParam(), 1.6, 1.5);
  std::cout << "p = " << GetParam() << " mm: nodes " << s.nodes << ", centre error " << 100 * s.centre_error
            << " %, profile error " << 100 * s.profile_error << " %, rigid/pressure "
            << s.k_rigid / s.k_pressure << ", " << s.seconds << " s\n";
  EXPECT_LT(std::abs(s.centre_error), 0.02);
  EXPECT_LT(s.profile_error, 0.02);
  EXPECT_GT(s.k_rigid, s.k_pressure);  // the rigid tip cannot tilt: stiffer
}

INSTANTIATE_TEST_SUITE_P(LoadRadius, RoarkValidation, ::testing::Values(0.0, 10.0, 20.0));

}  // namespace
}  // namespace beatsim::fem
