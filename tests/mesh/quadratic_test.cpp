// to_quadratic and mesh quality measures on hand-checkable inputs.
#include "mesh/quadratic.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh/quality.hpp"

namespace beatsim::mesh {
namespace {

// Two tets sharing the face (1, 2, 3): 5 corners, 9 distinct edges.
TetMesh two_tets() {
  TetMesh m;
  m.nodes.resize(5, 3);
  m.nodes << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  m.tets.resize(2, 4);
  m.tets << 0, 1, 2, 3, 1, 4, 2, 3;
  m.node_sets["corner"] = {0};
  return m;
}

TEST(ToQuadratic, OneNodePerEdgeAtItsMidpointInVtkOrder) {
  const TetMesh m = two_tets();
  ASSERT_GT(tet_volume(m, 0), 0);
  ASSERT_GT(tet_volume(m, 1), 0);
  const TetMesh q = to_quadratic(m);
  EXPECT_EQ(q.order(), 2);
  EXPECT_EQ(q.node_count(), 5 + 9);
  EXPECT_EQ(q.nodes.topRows(5), m.nodes);
  EXPECT_EQ(q.node_sets, m.node_sets);
  static constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  for (int t = 0; t < 2; ++t)
    for (int e = 0; e < 6; ++e)
      EXPECT_EQ(q.nodes.row(q.tets(t, 4 + e)),
                0.5 * (q.nodes.row(q.tets(t, kEdges[e][0])) + q.nodes.row(q.tets(t, kEdges[e][1]))));
  // The shared face's three edges have one mid node each, used by both tets: (1,2), (1,3), (2,3).
  EXPECT_EQ(q.tets(0, 5), q.tets(1, 4 + 2));  // edge (1,2): tet 0 col 5, tet 1 corners (0,2) -> col 6
  EXPECT_EQ(to_quadratic(q).tets, q.tets);    // idempotent
}

TEST(Quality, RegularTetMeasures) {
  TetMesh m;
  m.nodes.resize(4, 3);
  m.nodes << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;  // regular, edge 2 sqrt 2
  m.tets.resize(1, 4);
  m.tets << 0, 1, 2, 3;
  if (tet_volume(m, 0) < 0) std::swap(m.tets(0, 0), m.tets(0, 1));
  EXPECT_NEAR(tet_volume(m, 0), 8.0 / 3.0, 1e-12);
  const auto d = dihedral_range(m);
  EXPECT_NEAR(d.min_deg, std::acos(1.0 / 3.0) * 180 / M_PI, 1e-9);  // 70.53 deg
  EXPECT_NEAR(d.max_deg, d.min_deg, 1e-9);
  EXPECT_NEAR(max_radius_edge_ratio(m), std::sqrt(6.0) / 4, 1e-12);  // 0.612
}

}  // namespace
}  // namespace beatsim::mesh
