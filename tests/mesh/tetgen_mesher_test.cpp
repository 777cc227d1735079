// The TetGen wrapper on a PLC whose answer is known: a box.
#include "mesh/tetgen_mesher.hpp"

#include <gtest/gtest.h>

#include "mesh/quality.hpp"

namespace beatsim::mesh {
namespace {

// The box [0,2] x [0,1] x [0,1], with one extra point on its top face.
Plc box(bool close_it = true) {
  Plc plc;
  plc.points.resize(9, 3);
  plc.points << 0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0, 0, 0, 1, 2, 0, 1, 2, 1, 1, 0, 1, 1, 0.7, 0.3, 1;
  plc.facets = {{{0, 3, 2, 1}}, {{4, 5, 6, 7}, {8}}, {{0, 1, 5, 4}}, {{1, 2, 6, 5}}, {{2, 3, 7, 6}}};
  if (close_it) plc.facets.push_back({{3, 0, 4, 7}});
  return plc;
}

TEST(TetgenMesher, FillsABoxKeepingInputPoints) {
  for (int order : {1, 2}) {
    TetgenOptions o;
    o.order = order;
    o.max_volume = 0.01;
    const TetMesh m = tetrahedralize_plc(box(), o);
    EXPECT_EQ(m.tets.cols(), order == 2 ? 10 : 4);
    EXPECT_NEAR(total_volume(m), 2.0, 1e-12);
    EXPECT_GT(m.tet_count(), 200);  // the volume bound was applied
    for (int t = 0; t < m.tet_count(); ++t) {
      ASSERT_GT(tet_volume(m, t), 0);
      ASSERT_LE(tet_volume(m, t), 0.01 + 1e-12);
    }
    EXPECT_EQ(m.nodes.topRows(9), box().points);  // input points first, bit for bit
  }
}

TEST(TetgenMesher, PreserveBoundaryAddsNoBoundaryPoints) {
  TetgenOptions o;
  o.preserve_boundary = true;
  o.max_volume = 0.01;
  const TetMesh m = tetrahedralize_plc(box(), o);
  for (int v = 9; v < m.node_count(); ++v) {
    const Eigen::RowVector3d p = m.nodes.row(v);
    const bool on_boundary = p.x() < 1e-12 || p.x() > 2 - 1e-12 || p.y() < 1e-12 || p.y() > 1 - 1e-12 ||
                             p.z() < 1e-12 || p.z() > 1 - 1e-12;
    ASSERT_FALSE(on_boundary) << "Steiner point " << v << " on the boundary";
  }
}

TEST(TetgenMesher, RejectsBadOptionsAndReferences) {
  TetgenOptions o;
  o.radius_edge_ratio = 0.5;
  EXPECT_THROW(tetrahedralize_plc(box(), o), std::invalid_argument);
  o = {};
  o.order = 3;
  EXPECT_THROW(tetrahedralize_plc(box(), o), std::invalid_argument);
  Plc bad = box();
  bad.facets[0][0][0] = 42;
  EXPECT_THROW(tetrahedralize_plc(bad, {}), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::mesh
