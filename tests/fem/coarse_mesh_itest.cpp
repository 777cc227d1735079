// FEM on coarse membrane meshes with off-centre tips (the mesher bug of round 1: sliver prisms
// under a slab far thinner than the edge length made the FEM 70-100x too stiff). A 10-node mesh
// with 4.5-6 mm edges is coarse but not wrong: its centre deflection stays near Roark eq. 4.1.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fem/study.hpp"
#include "mesh/scene.hpp"

namespace beatsim::fem {
namespace {

TEST(CoarseMembrane, CentreDeflectionNearRoarkForOffCentreTips) {
  for (double h : {4.5, 6.0})
    for (double p : {10.0, 20.0}) {
      mesh::Scene s = mesh::load_scene("membrane");
      s.mesh.edge_length = h;
      s.mesh.order = 2;
      const StudyPoint r = indentation_study(s, p, s.membrane.thickness, 1.5, 9);
      RecordProperty("centre_error_h" + std::to_string(static_cast<int>(10 * h)) + "_p" +
                         std::to_string(static_cast<int>(p)),
                     std::to_string(r.centre_error));
      // The converged 10-node error is under 1 %; these coarse meshes (one layer of 10-node tets,
      // edges 3-4 times the thickness) measure 4-10 % stiff. The sliver bug gave -99 %.
      EXPECT_LT(std::abs(r.centre_error), 0.15) << "edge " << h << " mm, load radius " << p << " mm";
      EXPECT_GT(r.k_rigid, 0.9 * r.k_pressure) << "edge " << h << " mm, load radius " << p << " mm";
    }
}

}  // namespace
}  // namespace beatsim::fem
