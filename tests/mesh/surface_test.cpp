// Surfaces: the tet boundary is closed, 2-manifold and outward; the paper's 47-node surface.
#include "mesh/surface.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "mesh/delaunay_2d.hpp"
#include "mesh/heart_patch.hpp"
#include "mesh/membrane.hpp"
#include "mesh/quality.hpp"
#include "tests/mesh/default_meshes.hpp"

namespace beatsim::mesh {
namespace {

// Closed 2-manifold of genus 0, counted from the face list alone, outward by the enclosed volume.
void expect_closed_outward(const Surface& s, const TetMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto fh : s.mesh.faces()) {
    std::vector<int> v;
    for (const auto vh : s.mesh.fv_range(fh)) v.push_back(vh.idx());
    ASSERT_EQ(v.size(), 3u);
    for (int k = 0; k < 3; ++k)
      ++directed[{v[static_cast<std::size_t>(k)], v[static_cast<std::size_t>((k + 1) % 3)]}];
  }
  // Every directed edge once and its reverse once: each edge in exactly two faces, consistently.
  for (const auto& [e, count] : directed) {
    ASSERT_EQ(count, 1);
    ASSERT_EQ(directed.count({e.second, e.first}), 1u) << "open edge " << e.first << "-" << e.second;
  }
  const long V = static_cast<long>(s.mesh.n_vertices()), E = static_cast<long>(directed.size() / 2),
             F = static_cast<long>(s.mesh.n_faces());
  EXPECT_EQ(V - E + F, 2);
  for (const auto heh : s.mesh.halfedges()) ASSERT_FALSE(s.mesh.is_boundary(heh));
  EXPECT_NEAR(enclosed_volume(s.mesh), total_volume(m), 1e-9 * total_volume(m));
  EXPECT_GT(enclosed_volume(s.mesh), 0);
  for (std::size_t i = 0; i < s.node_ids.size(); ++i) {
    const auto p = s.mesh.point(TriMesh::VertexHandle(static_cast<int>(i)));
    ASSERT_EQ(p[0], m.nodes(s.node_ids[i], 0));
    ASSERT_EQ(p[2], m.nodes(s.node_ids[i], 2));
  }
}

TEST(Surface, MembraneBoundaryIsClosedManifoldAndOutward) {
  const TetMesh& m = test::default_membrane(1);
  const Surface s = boundary_surface(m);
  expect_closed_outward(s, m);
  // The surface nodes are exactly the top, bottom and side-wall nodes.
  std::set<int> faces_nodes;
  for (const char* name : {"top", "bottom", "clamp"})
    faces_nodes.insert(m.set(name).begin(), m.set(name).end());
  EXPECT_EQ(std::set<int>(s.node_ids.begin(), s.node_ids.end()), faces_nodes);
}

TEST(Surface, QuadraticBoundarySplitIntoFour) {
  const TetMesh& m = test::default_membrane(2);
  const Surface corners = boundary_surface(m);
  const Surface split = boundary_surface(m, true);
  expect_closed_outward(corners, m);
  expect_closed_outward(split, m);
  EXPECT_EQ(split.mesh.n_faces(), 4 * corners.mesh.n_faces());
}

TEST(Surface, HeartPatchBoundaryIsClosedManifoldAndOutward) {
  const TetMesh m = make_heart_patch_mesh(load_scene("heart_patch"));
  expect_closed_outward(boundary_surface(m), m);
}

TEST(Surface, PaperSurfaceHas47NodesAndCoversTheDisc) {
  const TetMesh& m = test::default_membrane(1);
  const Surface s = paper_surface(m);
  ASSERT_EQ(s.mesh.n_vertices(), 47u);
  // Euler for a triangulated disc with h = 16 hull vertices: F = 2n - 2 - h.
  EXPECT_EQ(s.mesh.n_faces(), 2u * 47 - 2 - 16);
  double area = 0;
  for (const auto fh : s.mesh.faces()) {
    auto it = s.mesh.cfv_iter(fh);
    const auto a = s.mesh.point(*it++), b = s.mesh.point(*it++), c = s.mesh.point(*it);
    const double z = OpenMesh::cross(b - a, c - a)[2] / 2;  // normals towards the cameras (+z)
    EXPECT_GT(z, 0);
    area += z;
  }
  EXPECT_NEAR(area, 8 * 39.0 * 39.0 * std::sin(2 * std::numbers::pi / 16), 1e-9);  // the 16-gon
  for (std::size_t i = 0; i < 31; ++i) EXPECT_EQ(s.node_ids[i], m.set("dots")[i]);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(s.node_ids[31 + i], m.set("rim")[i]);
}

TEST(Delaunay2d, EmptyCircumcirclesOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 40; ++i) p.emplace_back(u(rng), u(rng));
  const Eigen::MatrixX3i t = delaunay_2d(p);
  for (int f = 0; f < t.rows(); ++f) {
    const Eigen::Vector2d a = p[static_cast<std::size_t>(t(f, 0))], b = p[static_cast<std::size_t>(t(f, 1))],
                          c = p[static_cast<std::size_t>(t(f, 2))];
    ASSERT_GT((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x(), 0);  // counter-clockwise
    // Circumcentre by solving |x - a| = |x - b| = |x - c|.
    Eigen::Matrix2d M;
    M << (b - a).transpose(), (c - a).transpose();
    const Eigen::Vector2d rhs(0.5 * (b.squaredNorm() - a.squaredNorm()),
                              0.5 * (c.squaredNorm() - a.squaredNorm()));
    const Eigen::Vector2d x = M.fullPivLu().solve(rhs);
    const double r = (x - a).norm();
    for (std::size_t k = 0; k < p.size(); ++k) EXPECT_GE((p[k] - x).norm(), r - 1e-6);
  }
}

TEST(Delaunay2d, RejectsDegenerateInput) {
  EXPECT_THROW(delaunay_2d({{0, 0}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(delaunay_2d({{0, 0}, {1, 0}, {2, 0}, {3, 0}}), std::invalid_argument);
  EXPECT_THROW(delaunay_2d({{0, 0}, {1, 0}, {0, 1}, {0, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::mesh
