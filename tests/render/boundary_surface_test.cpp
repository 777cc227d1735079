// Boundary extraction and the stand-in preview mesh: counts, orientation, closedness.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <utility>

#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/preview_mesh.hpp"

namespace beatsim::render {
namespace {

mesh::TetMesh single_tet() {
  mesh::TetMesh m;
  m.nodes.resize(4, 3);
  m.nodes << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.tets.resize(1, 4);
  m.tets << 0, 1, 2, 3;
  return m;
}

// Signed volume enclosed by a closed triangle surface (divergence theorem); > 0 iff outward.
double enclosed_volume(const Surface& s) {
  double v = 0;
  for (int f = 0; f < s.triangles.rows(); ++f) {
    const Eigen::Vector3d a = s.vertices.row(s.triangles(f, 0)), b = s.vertices.row(s.triangles(f, 1)),
                          c = s.vertices.row(s.triangles(f, 2));
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

double tet_volume_sum(const mesh::TetMesh& m) {
  double v = 0;
  for (int t = 0; t < m.tet_count(); ++t) {
    const Eigen::Vector3d x0 = m.nodes.row(m.tets(t, 0));
    const Eigen::Vector3d a = Eigen::Vector3d(m.nodes.row(m.tets(t, 1))) - x0;
    const Eigen::Vector3d b = Eigen::Vector3d(m.nodes.row(m.tets(t, 2))) - x0;
    const Eigen::Vector3d c = Eigen::Vector3d(m.nodes.row(m.tets(t, 3))) - x0;
    v += a.cross(b).dot(c) / 6;
  }
  return v;
}

TEST(BoundarySurface, SingleTetHasFourOutwardFaces) {
  const Surface s = boundary_surface(single_tet());
  EXPECT_EQ(s.triangles.rows(), 4);
  EXPECT_EQ(s.vertices.rows(), 4);
  EXPECT_NEAR(enclosed_volume(s), 1.0 / 6, 1e-12);
}

TEST(BoundarySurface, SharedFaceIsInterior) {
  mesh::TetMesh m = single_tet();
  m.nodes.conservativeResize(5, 3);
  m.nodes.row(4) << 1, 1, 1;  // on the other side of face (1,2,3)
  m.tets.conservativeResize(2, 4);
  m.tets.row(1) << 1, 2, 3, 4;
  const Eigen::Vector3d a = m.nodes.row(2) - m.nodes.row(1), b = m.nodes.row(3) - m.nodes.row(1),
                        c = m.nodes.row(4) - m.nodes.row(1);
  if (a.cross(b).dot(c) < 0) m.tets.row(1) << 1, 3, 2, 4;
  const Surface s = boundary_surface(m);
  EXPECT_EQ(s.triangles.rows(), 6);
  EXPECT_NEAR(enclosed_volume(s), tet_volume_sum(m), 1e-12);
}

TEST(BoundarySurface, PreviewPlateIsClosedAndOriented) {
  for (const char* name : {"membrane", "heart_patch"}) {
    const mesh::TetMesh m = preview_mesh(mesh::load_scene(name), 6, 5, 2);
    EXPECT_EQ(m.tet_count(), 6 * 6 * 5 * 2);
    const Surface s = boundary_surface(m);
    // Boundary of a structured nx x ny x nz block: 2 triangles per boundary quad.
    EXPECT_EQ(s.triangles.rows(), 2 * 2 * (6 * 5 + 6 * 2 + 5 * 2)) << name;
    // Every edge of a closed manifold surface is used once in each direction.
    std::map<std::pair<int, int>, int> edges;
    for (int f = 0; f < s.triangles.rows(); ++f)
      for (int k = 0; k < 3; ++k) ++edges[{s.triangles(f, k), s.triangles(f, (k + 1) % 3)}];
    for (const auto& [e, count] : edges) {
      EXPECT_EQ(count, 1) << name;
      EXPECT_EQ(edges.count({e.second, e.first}), 1u) << name;
    }
    EXPECT_NEAR(enclosed_volume(s), tet_volume_sum(m), 1e-9 * tet_volume_sum(m)) << name;
    EXPECT_GT(tet_volume_sum(m), 0) << name;
  }
}

TEST(BoundarySurface, QuadraticTetsUseCorners) {
  mesh::TetMesh m = single_tet();
  m.nodes.conservativeResize(10, 3);
  for (int i = 4; i < 10; ++i) m.nodes.row(i) << 0.1 * i, 0.2, 0.3;
  m.tets.resize(1, 10);
  m.tets << 0, 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const Surface s = boundary_surface(m);
  EXPECT_EQ(s.vertices.rows(), 4);
  EXPECT_EQ(s.triangles.rows(), 4);
}

TEST(BoundarySurface, BadNodeIdThrows) {
  mesh::TetMesh m = single_tet();
  m.tets(0, 2) = 7;
  EXPECT_THROW(boundary_surface(m), std::invalid_argument);
  EXPECT_THROW(preview_mesh(mesh::load_scene("membrane"), 0, 1, 1), std::invalid_argument);
}

TEST(BoundarySurface, GatherPicksMeshNodes) {
  const mesh::TetMesh m = preview_mesh(mesh::load_scene("membrane"), 3, 3, 2);
  const Surface s = boundary_surface(m);
  Eigen::MatrixXd per_node(m.node_count(), 1);
  for (int i = 0; i < m.node_count(); ++i) per_node(i, 0) = 10.0 * i;
  const Eigen::MatrixXd g = gather_to_surface(s, per_node);
  ASSERT_EQ(g.rows(), s.vertices.rows());
  for (int i = 0; i < g.rows(); ++i) EXPECT_EQ(g(i, 0), 10.0 * s.mesh_nodes[static_cast<size_t>(i)]);
}

}  // namespace
}  // namespace beatsim::render
