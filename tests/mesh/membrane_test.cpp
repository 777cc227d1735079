// Membrane mesher: validity, exact tracked nodes, volume, node sets, refinement, bad input.
#include "mesh/membrane.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <utility>

#include "mesh/quality.hpp"
#include "tests/mesh/default_meshes.hpp"

namespace beatsim::mesh {
namespace {

using ::testing::HasSubstr;

Scene membrane(int order = 1, int refine = 0) {
  Scene s = load_scene("membrane");
  s.mesh.order = order;
  s.mesh.refine = refine;
  return s;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

bool contains(const std::set<int>& s, int x) { return s.count(x) > 0; }

bool contains(const std::set<std::pair<long, long>>& s, std::pair<long, long> x) { return s.count(x) > 0; }

Eigen::Vector3d node(const TetMesh& m, int i) { return m.nodes.row(i).transpose(); }

TEST(Membrane, EveryTetHasPositiveVolume) {
  for (int order : {1, 2}) {
    const TetMesh& m = test::default_membrane(order);
    ASSERT_GT(m.tet_count(), 1000);
    EXPECT_EQ(m.order(), order);
    for (int t = 0; t < m.tet_count(); ++t) ASSERT_GT(tet_volume(m, t), 0) << "tet " << t;
  }
}

TEST(Membrane, DefaultMeshMeetsTheQualityBound) {
  const Scene s = membrane(2);
  const TetMesh& m = test::default_membrane(2);
  EXPECT_LE(max_radius_edge_ratio(m), s.mesh.radius_edge_ratio);  // the scene's TetGen -q bound
  EXPECT_GT(dihedral_range(m).min_deg, 10.0);                     // no slivers (free TetGen: ~6)
}

TEST(Membrane, LayersThroughTheThickness) {
  Scene s = membrane();
  s.mesh.edge_length = 8;
  const TetMesh one = make_membrane_mesh(s, {Eigen::Vector2d::Zero()}, 1);
  const TetMesh three = make_membrane_mesh(s, {Eigen::Vector2d::Zero()}, 3);
  const auto top = one.set("top").size();
  EXPECT_EQ(one.set("bottom").size(), top);
  EXPECT_EQ(static_cast<std::size_t>(one.node_count()), 2 * top);
  EXPECT_EQ(static_cast<std::size_t>(three.node_count()), 4 * top);
  EXPECT_EQ(three.tet_count(), 3 * one.tet_count());
  EXPECT_NEAR(total_volume(three), total_volume(one), 1e-9 * total_volume(one));
  EXPECT_EQ(membrane_layers(s), 1);  // 1.6 mm / 8 mm rounds to 0, at least 1
}

TEST(Membrane, VolumeIsThePrismOverTheRimPolygon) {
  const Scene s = membrane();
  const TetMesh& m = test::default_membrane(1);
  const double a = s.membrane.radius, t = s.membrane.thickness;
  // The rim polygon: top nodes exactly on r = a (Steiner points on chords lie inside).
  int n = 0;
  for (int v = 0; v < m.node_count(); ++v)
    if (std::abs(m.nodes(v, 2)) < 1e-12 && std::abs(node(m, v).head<2>().norm() - a) < 1e-9) ++n;
  ASSERT_GE(n, 16);
  EXPECT_LE(2 * a * std::sin(std::numbers::pi / n), s.mesh.edge_length + 1e-9);  // segment <= h
  const double exact_disc = std::numbers::pi * a * a * t;
  const double polygon_prism = 0.5 * n * a * a * std::sin(2 * std::numbers::pi / n) * t;
  const double v = total_volume(m);
  EXPECT_NEAR(v, polygon_prism, 1e-9 * polygon_prism);
  // Discretisation error of an inscribed n-gon: 1 - sin(2 pi/n)/(2 pi/n) <= (2 pi/n)^2 / 6.
  const double bound = exact_disc * std::pow(2 * std::numbers::pi / n, 2) / 6;
  EXPECT_LT(v, exact_disc);
  EXPECT_LE(exact_disc - v, bound);
}

TEST(Membrane, DotsAndRimNodesAreNodesExactly) {
  const Scene s = membrane(2);
  const TetMesh& m = test::default_membrane(2);
  const auto& dots = m.set("dots");
  ASSERT_EQ(dots.size(), 31u);
  for (std::size_t d = 0; d < dots.size(); ++d) {
    const Eigen::Vector3d want(s.membrane.dots[d].x(), s.membrane.dots[d].y(), 0);
    EXPECT_LT((node(m, dots[d]) - want).norm(), 1e-9) << "dot " << d;
  }
  const auto& rim = m.set("rim");
  ASSERT_EQ(rim.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    const double phi = 2 * std::numbers::pi * i / 16;
    const Eigen::Vector3d want(39 * std::cos(phi), 39 * std::sin(phi), 0);
    EXPECT_LT((node(m, rim[static_cast<std::size_t>(i)]) - want).norm(), 1e-9) << "rim node " << i;
  }
}

TEST(Membrane, NodeSetsAreConsistent) {
  const Scene s = membrane(2);
  const TetMesh& m = test::default_membrane(2);
  const std::set<int> top(m.set("top").begin(), m.set("top").end()),
      bottom(m.set("bottom").begin(), m.set("bottom").end()),
      clamp(m.set("clamp").begin(), m.set("clamp").end());
  for (int id : m.set("rim")) EXPECT_TRUE(contains(clamp, id) && contains(top, id));
  for (int id : m.set("dots")) EXPECT_TRUE(contains(top, id));
  for (int id : top) EXPECT_NEAR(m.nodes(id, 2), 0, 1e-12);
  for (int id : bottom) EXPECT_NEAR(m.nodes(id, 2), -s.membrane.thickness, 1e-12);
  const double a = s.membrane.radius, apothem = a * std::cos(std::numbers::pi / 96);
  for (int id : clamp) {
    const double r = node(m, id).head<2>().norm();
    EXPECT_TRUE(r <= a + 1e-9 && r >= apothem - 1e-9) << r;
  }
  // Every node off the side wall lies strictly inside the rim circle.
  int interior = 0;
  for (int v = 0; v < m.node_count(); ++v)
    if (!clamp.count(v)) interior += node(m, v).head<2>().norm() < a - 1e-9;
  EXPECT_EQ(interior, m.node_count() - static_cast<int>(clamp.size()));
  // Each set lists distinct nodes; top and bottom are disjoint.
  for (const auto& [name, ids] : m.node_sets)
    EXPECT_EQ(std::set<int>(ids.begin(), ids.end()).size(), ids.size()) << name;
  for (int id : top) EXPECT_FALSE(contains(bottom, id));
  const auto& ind = m.set("indenter");
  EXPECT_EQ(ind, m.set("tip0"));
  EXPECT_GE(ind.size(), 13u);                     // 12-gon + centre at least
  EXPECT_TRUE(contains(ind, m.set("dots")[15]));  // the centre dot is the tip's centre
  for (int id : ind) {
    EXPECT_TRUE(contains(top, id));
    EXPECT_LE(node(m, id).head<2>().norm(), s.mesh.indenter_radius + 1e-9);
  }
  // Finer inside the tip: no edge between tip nodes is longer than the tip radius (half the
  // default edge length), so the patch is resolved by its own polygon and centre.
  const double side = s.mesh.indenter_radius;
  std::set<int> inside(ind.begin(), ind.end());
  for (int t = 0; t < m.tet_count(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (inside.count(m.tets(t, i)) && inside.count(m.tets(t, j))) {
          EXPECT_LE((node(m, m.tets(t, i)) - node(m, m.tets(t, j))).norm(), side + 1e-9);
        }
}

TEST(Membrane, RefinementRaisesTheNodeCountAsAsked) {
  Scene s = membrane();
  s.mesh.edge_length = 6;
  int previous_nodes = 0, previous_top = 0;
  for (int refine : {0, 1}) {
    s.mesh.refine = refine;
    const TetMesh m = make_membrane_mesh(s);
    const int top = static_cast<int>(m.set("top").size());
    if (refine > 0) {
      // Halving the edge length about quadruples the surface nodes (area / h^2).
      EXPECT_GT(top, 3 * previous_top) << "refine " << refine;
      EXPECT_GT(m.node_count(), 3 * previous_nodes) << "refine " << refine;
    }
    previous_nodes = m.node_count();
    previous_top = top;
  }
}

TEST(Membrane, QuadraticMidNodesSitAtEdgeMidpoints) {
  const TetMesh& m = test::default_membrane(2);
  ASSERT_EQ(m.tets.cols(), 10);
  static constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};  // VTK order
  std::set<int> corners, mids;
  for (int t = 0; t < m.tet_count(); ++t) {
    for (int k = 0; k < 4; ++k) corners.insert(m.tets(t, k));
    for (int e = 0; e < 6; ++e) {
      mids.insert(m.tets(t, 4 + e));
      const Eigen::Vector3d mid = 0.5 * (node(m, m.tets(t, kEdges[e][0])) + node(m, m.tets(t, kEdges[e][1])));
      ASSERT_LT((node(m, m.tets(t, 4 + e)) - mid).norm(), 1e-12) << "tet " << t << " edge " << e;
    }
  }
  for (int id : mids) EXPECT_FALSE(corners.count(id));
  EXPECT_EQ(corners.size() + mids.size(), static_cast<std::size_t>(m.node_count()));
}

TEST(Membrane, SeveralTipsEachGetAResolvedPatch) {
  Scene s = membrane();
  s.mesh.edge_length = 6;  // coarse: the tip patches keep their own resolution
  const std::vector<Eigen::Vector2d> tips{{10, 3}, {-2, -1}, {-20, 15}};
  const TetMesh m = make_membrane_mesh(s, tips);
  for (std::size_t k = 0; k < tips.size(); ++k) {
    const auto& ids = m.set("tip" + std::to_string(k));
    EXPECT_GE(ids.size(), 13u);
    bool has_centre = false;
    for (int id : ids) {
      const double d = (node(m, id).head<2>() - tips[k]).norm();
      EXPECT_LE(d, s.mesh.indenter_radius + 1e-9);
      has_centre |= d < 1e-12;
    }
    EXPECT_TRUE(has_centre) << "tip " << k;
  }
  EXPECT_EQ(m.set("indenter"), m.set("tip1"));  // the tip nearest the centre
  EXPECT_THROW(m.set("tip3"), std::out_of_range);
}

TEST(Membrane, TipTouchingADotIsHandled) {
  Scene s = membrane();
  s.mesh.edge_length = 6;
  const Eigen::Vector2d dot = s.membrane.dots[16];  // (15, 0)
  // A tip centred near a dot reuses the dot; a tip whose circle passes through a dot takes the dot
  // as a polygon vertex.
  for (const Eigen::Vector2d& tip :
       {Eigen::Vector2d(dot + Eigen::Vector2d(0.01, 0)),
        Eigen::Vector2d(dot + 1.5 * Eigen::Vector2d(std::cos(0.3), std::sin(0.3)))}) {
    const TetMesh m = make_membrane_mesh(s, {tip});
    for (int t = 0; t < m.tet_count(); ++t) ASSERT_GT(tet_volume(m, t), 0);
    EXPECT_TRUE(contains(m.set("tip0"), m.set("dots")[16]));
    EXPECT_LT((node(m, m.set("dots")[16]).head<2>() - dot).norm(), 1e-12);
  }
}

TEST(Membrane, BadInputGivesClearErrors) {
  const Scene s = membrane();
  try {
    make_membrane_mesh(s, {{37.5, 0}});
    FAIL() << "tip circle crossing the rim accepted";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("crosses"));
    EXPECT_THAT(e.what(), HasSubstr("membrane.yaml"));
  }
  EXPECT_THAT(
      [&] {
        make_membrane_mesh(s, {{0, 0}, {2, 0}});
      },
      ::testing::ThrowsMessage<SceneError>(HasSubstr("overlap")));
  Scene bad = s;
  bad.mesh.edge_length = 0;
  EXPECT_THAT([&] { make_membrane_mesh(bad); },
              ::testing::ThrowsMessage<SceneError>(HasSubstr("edge_length")));
  bad = s;
  bad.mesh.refine = -1;
  EXPECT_THAT([&] { make_membrane_mesh(bad); }, ::testing::ThrowsMessage<SceneError>(HasSubstr("refine")));
  bad = s;
  bad.mesh.indenter_radius = -1;
  EXPECT_THAT([&] { make_membrane_mesh(bad); },
              ::testing::ThrowsMessage<SceneError>(HasSubstr("indenter_radius")));
  bad = s;
  bad.membrane.dots.push_back({38.9, 0});  // closer to the rim than the polygon allows
  EXPECT_THAT([&] { make_membrane_mesh(bad); }, ::testing::ThrowsMessage<SceneError>(HasSubstr("dot 31")));
  // Two dots on one tip's circle, neither at a vertex after turning the polygon onto the first.
  bad = s;
  const double r = s.mesh.indenter_radius;
  bad.membrane.dots = {{r, 0}, {r * std::cos(0.25), r * std::sin(0.25)}};
  EXPECT_THAT(
      [&] {
        make_membrane_mesh(bad, {{0, 0}});
      },
      ::testing::ThrowsMessage<SceneError>(HasSubstr("rim of tip 0")));
  bad = s;
  bad.membrane.dots.push_back(bad.membrane.dots[3]);  // a duplicate dot
  EXPECT_THAT([&] { make_membrane_mesh(bad); }, ::testing::ThrowsMessage<SceneError>(HasSubstr("coincide")));
  EXPECT_THROW(make_membrane_mesh(load_scene("heart_patch")), SceneError);
}

// Coarse meshes with off-centre tips: a slab far thinner than the edge length used to give top
// triangles of 0.4 deg (TetGen's Steiner points nearly collinear on the top facet), swept into
// sliver prisms (min dihedral 0.1-0.8 deg) that made the FEM tens of times too stiff. Every
// coarse mesh must now be sliver-free, full (the right volume) and a clean sweep: each bottom
// node under a top node.
TEST(Membrane, CoarseMeshesWithOffCentreTipsHaveNoSlivers) {
  for (double h : {3.0, 4.5, 6.0})
    for (const Eigen::Vector2d& tip :
         {Eigen::Vector2d(10, 0), Eigen::Vector2d(-12, 8), Eigen::Vector2d(20, 0)}) {
      Scene s = membrane();
      s.mesh.edge_length = h;
      const TetMesh m = make_membrane_mesh(s, {tip});
      const std::string what = "edge " + std::to_string(h) + " tip (" + std::to_string(tip.x()) + ", " +
                               std::to_string(tip.y()) + ")";
      EXPECT_GT(dihedral_range(m).min_deg, 10.0) << what;
      EXPECT_LT(max_radius_edge_ratio(m), 3.0) << what;
      const double a = s.membrane.radius, t = s.membrane.thickness;
      // The rim is a polygon of membrane_rim_segments sides: its area is the exact reference.
      const int n = membrane_rim_segments(s);
      const double polygon = 0.5 * n * a * a * std::sin(2 * std::numbers::pi / n);
      EXPECT_NEAR(total_volume(m), polygon * t, 1e-9 * polygon * t) << what;
      const auto& top = m.set("top");
      const auto& bottom = m.set("bottom");
      ASSERT_EQ(bottom.size(), top.size()) << what;
      std::set<std::pair<long, long>> below;
      for (int b : bottom) below.emplace(std::lround(1e6 * m.nodes(b, 0)), std::lround(1e6 * m.nodes(b, 1)));
      for (int v : top)
        ASSERT_TRUE(contains(
            below, std::pair<long, long>(std::lround(1e6 * m.nodes(v, 0)), std::lround(1e6 * m.nodes(v, 1)))))
            << what << ": no bottom node under top node " << v;
      for (int tt = 0; tt < m.tet_count(); ++tt) ASSERT_GT(tet_volume(m, tt), 0) << what;
    }
}

}  // namespace
}  // namespace beatsim::mesh
