// The stand-in dent: depth is the stylus' penetration below the nearest top vertex, the dent's
// deepest point is under the stylus with exactly that depth, and nothing moves without contact.
#include <gtest/gtest.h>

#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/dent_model.hpp"
#include "render/preview_mesh.hpp"

namespace beatsim::render {
namespace {

TEST(DentModel, DepthAndShape) {
  const mesh::TetMesh m = preview_mesh(mesh::load_scene("membrane"), 10, 10, 1);
  const Surface s = boundary_surface(m);
  const DentModel dent(s, DentModel::vertices_of(s, m.node_sets.at("top")), 5.0);
  Eigen::MatrixX3d p;
  Eigen::VectorXd mag;
  Dent d = dent.apply({0, 0, 3}, p, mag);  // above the membrane (top at z = 0)
  EXPECT_FALSE(d.contact_flag);
  EXPECT_EQ(mag.maxCoeff(), 0);
  EXPECT_TRUE(p.isApprox(s.vertices));
  d = dent.apply({0.1, -0.1, -2}, p, mag);
  ASSERT_TRUE(d.contact_flag);
  EXPECT_NEAR(d.depth_mm, 2.0, 1e-12);  // the centre node is at z = 0
  EXPECT_NEAR(d.contact.head<2>().norm(), 0, 1e-9);
  EXPECT_NEAR(mag.maxCoeff(), 2.0, 1e-12);
  // Gaussian fall-off: a top vertex at distance r moved by d exp(-r^2 / (2 w^2)).
  for (int v : DentModel::vertices_of(s, m.node_sets.at("top"))) {
    const double r2 = s.vertices.row(v).head<2>().squaredNorm();
    EXPECT_NEAR(s.vertices(v, 2) - p(v, 2), 2.0 * std::exp(-r2 / 50), 1e-12);
  }
  EXPECT_THROW(DentModel(s, {}, 5.0), std::invalid_argument);
  EXPECT_THROW(DentModel(s, {0}, 0.0), std::invalid_argument);
}

TEST(DentModel, ScriptedPressReachesItsDepth) {
  EXPECT_NEAR(scripted_stylus(0, 4, 0, 3).z(), 10, 1e-12);
  EXPECT_NEAR(scripted_stylus(2, 4, 0, 3).z(), -3, 1e-12);
  EXPECT_NEAR(scripted_stylus(4 - 1e-9, 4, 0, 3).z(), 10, 1e-6);
}

}  // namespace
}  // namespace beatsim::render
