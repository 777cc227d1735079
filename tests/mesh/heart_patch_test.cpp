// Heart patch mesher: a curved slab with exact tracked nodes and a fixed base.
#include "mesh/heart_patch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "mesh/make_mesh.hpp"
#include "mesh/quality.hpp"
#include "mesh/surface.hpp"

namespace beatsim::mesh {
namespace {

double dome(double x, double y) { return 15.0 * (1 - (x / 40) * (x / 40) - (y / 30) * (y / 30)); }

TEST(HeartPatch, TrackedGridIsTheHandCountedOne) {
  const Scene s = load_scene("heart_patch");
  const auto pts = heart_tracked_points(s.heart);
  // Pitch 10 inside the ellipse of semi-axes 35 x 25: rows y = 20, 10, 0, -10, -20 hold
  // 5, 7, 7, 7, 5 points (|x| <= 21, 32, 35, 32, 21).
  ASSERT_EQ(pts.size(), 31u);
  EXPECT_EQ(pts.front(), Eigen::Vector2d(-20, 20));
  EXPECT_EQ(pts.back(), Eigen::Vector2d(20, -20));
  EXPECT_EQ(pts[15], Eigen::Vector2d(0, 0));
}

TEST(HeartPatch, SlabBetweenDomeAndBaseWithExactTrackedNodes) {
  for (int order : {1, 2}) {
    Scene s = load_scene("heart_patch");
    s.mesh.order = order;
    const TetMesh m = make_mesh(s);
    EXPECT_EQ(m.order(), order);
    for (int t = 0; t < m.tet_count(); ++t) ASSERT_GT(tet_volume(m, t), 0) << "tet " << t;
    const auto pts = heart_tracked_points(s.heart);
    const auto& tracked = m.set("tracked");
    ASSERT_EQ(tracked.size(), pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Eigen::Vector3d want(pts[k].x(), pts[k].y(), dome(pts[k].x(), pts[k].y()));
      EXPECT_LT((m.nodes.row(tracked[k]).transpose() - want).norm(), 1e-9) << "tracked " << k;
    }
    const auto &top = m.set("top"), &base = m.set("base");
    // Corners lie on the dome and the base; quadratic mid-edge nodes on straight edges (below).
    std::set<int> corners;
    for (int t = 0; t < m.tet_count(); ++t)
      for (int k = 0; k < 4; ++k) corners.insert(m.tets(t, k));

    EXPECT_GT(base.size(), 100u);
    std::set<int> top_set(top.begin(), top.end());
    for (int id : tracked) EXPECT_TRUE(top_set.count(id));
    for (int id : base) {
      EXPECT_FALSE(top_set.count(id));
      if (!corners.count(id)) continue;
      EXPECT_NEAR(m.nodes(id, 2), dome(m.nodes(id, 0), m.nodes(id, 1)) - 12.0, 1e-9);
    }
    for (int id : top)
      if (corners.count(id)) {
        EXPECT_NEAR(m.nodes(id, 2), dome(m.nodes(id, 0), m.nodes(id, 1)), 1e-9);
      }
    // The shear keeps volume up to the polygonal outline and the piecewise linear top and base.
    const double exact = std::numbers::pi * 40 * 30 * 12;
    EXPECT_NEAR(total_volume(m), exact, 0.01 * exact);
    if (order == 2) {
      static constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
      for (int t = 0; t < m.tet_count(); ++t)
        for (int e = 0; e < 6; ++e)
          ASSERT_LT((m.nodes.row(m.tets(t, 4 + e)) -
                     0.5 * (m.nodes.row(m.tets(t, kEdges[e][0])) + m.nodes.row(m.tets(t, kEdges[e][1]))))
                        .norm(),
                    1e-12);
    }
  }
}

TEST(HeartPatch, SetsLieOnTheBoundaryAndMeetTheQualityBound) {
  Scene s = load_scene("heart_patch");
  s.mesh.order = 2;
  const TetMesh m = make_heart_patch_mesh(s);
  EXPECT_LE(max_radius_edge_ratio(m), s.mesh.radius_edge_ratio);
  const Surface skin = boundary_surface(m, true);  // corner and mid-edge nodes of boundary faces
  const std::set<int> on_skin(skin.node_ids.begin(), skin.node_ids.end());
  std::set<int> all;
  for (const char* name : {"top", "base", "side"})
    for (int id : m.set(name)) {
      EXPECT_TRUE(on_skin.count(id)) << name << " node " << id << " is not on the boundary";
      all.insert(id);
    }
  EXPECT_EQ(all, on_skin);  // and the three sets cover the whole boundary
  for (int id : m.set("side")) {
    const double x = m.nodes(id, 0) / 40, y = m.nodes(id, 1) / 30;
    EXPECT_NEAR(x * x + y * y, 1.0, 0.01);  // on the outline polygon, inscribed in the ellipse
  }
}

TEST(HeartPatch, RefinementRaisesTheTetCount) {
  Scene s = load_scene("heart_patch");
  s.mesh.edge_length = 8;
  const int coarse = make_heart_patch_mesh(s).tet_count();
  s.mesh.refine = 1;
  const int fine = make_heart_patch_mesh(s).tet_count();
  EXPECT_GT(fine, 5 * coarse);  // volume / h^3: about 8 times
}

TEST(HeartPatch, BadInputGivesClearErrors) {
  Scene s = load_scene("heart_patch");
  s.heart.tracked_spacing = 100;
  EXPECT_THROW(make_heart_patch_mesh(s), SceneError);
  s = load_scene("heart_patch");
  s.heart.thickness = 0;
  EXPECT_THROW(make_heart_patch_mesh(s), SceneError);
  EXPECT_THROW(make_heart_patch_mesh(load_scene("membrane")), SceneError);
}

}  // namespace
}  // namespace beatsim::mesh
