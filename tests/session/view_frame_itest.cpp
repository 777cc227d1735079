// The wiring of `beatsim view` (apps/session/view_frame.hpp) on a real FEM stage: the snapshot's surface
// reaches the viewer as positions and |u| against the mesh's rest nodes, the 31 dots follow their
// nodes and are lost under the stylus, and the display toggles give the paper's collision test and
// the Roark oracle (checked against eq. 4.1 written out here) instead of the loop's values.
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <utility>
#include <vector>

#include "apps/session/fem_stage.hpp"
#include "apps/session/view_frame.hpp"

namespace beatsim::session {
namespace {

using namespace beatsim::haptic;  // the servo core's values the stages fill

struct Fixture {
  mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  FemMembraneStage stage{scene, [](const Eigen::Vector3d&, double) { return Eigen::Vector3d::Zero(); }, 6};
  session::SessionSnapshot snap;
  Fixture() {
    // 1 N pressing on the face under the centre.
    haptic::ContactModel out;
    const haptic::SurfacePoint under = haptic::closest_point(stage.surface(), {0.5, 0.5, 0}, 10);
    haptic::ContactFeedback fb;
    fb.contact = true;
    fb.triangle = under.triangle;
    fb.bary = under.bary;
    fb.force_on_tissue = {0, 0, -1};
    fb.stylus = {0.5, 0.5, -1};
    stage.refresh(0.1, fb, 1, out);
    snap.surface = out.surface.positions;
    snap.triangles = out.surface.triangles;
    snap.node_ids = out.surface.node_ids;
    snap.stylus = {0.5, 0.5, -1};
    snap.proxy = {0.5, 0.5, -0.4};
    snap.force = {0, 0, 0.8};
    snap.contact = true;
    snap.depth = 0.6;
  }
};

TEST(ViewFrame, SnapshotBecomesTheViewersValues) {
  Fixture f;
  const mesh::TetMesh& m = f.stage.model().mesh();
  ViewFrame frame(m, f.snap, f.scene);
  ASSERT_EQ(frame.rest.vertices.rows(), static_cast<Eigen::Index>(f.snap.surface.size()));
  ASSERT_EQ(frame.rest.triangles.rows(), static_cast<Eigen::Index>(f.snap.triangles.size()));
  const render::ToolState tool = frame.update(f.snap, false, false);
  Eigen::Index deepest = 0;
  for (Eigen::Index v = 0; v < frame.positions.rows(); ++v) {
    const Eigen::Vector3d rest = m.nodes.row(f.snap.node_ids[static_cast<size_t>(v)]).transpose();
    EXPECT_EQ(frame.positions.row(v), f.snap.surface[static_cast<size_t>(v)].transpose());
    EXPECT_NEAR(frame.magnitude(v), (f.snap.surface[static_cast<size_t>(v)] - rest).norm(), 1e-12);
    if (frame.magnitude(v) > frame.magnitude(deepest)) deepest = v;
  }
  EXPECT_GT(frame.magnitude(deepest), 0.05);                         // 1 N dents the membrane
  EXPECT_LT(frame.rest.vertices.row(deepest).head<2>().norm(), 10);  // under the load
  // The 31 dots: their nodes' positions; those within 4 mm (in plan) of the stylus are lost.
  ASSERT_EQ(frame.dots.rows(), 31);
  int lost = 0, expect_lost = 0;
  for (Eigen::Index d = 0; d < 31; ++d) {
    const int node = m.set("dots")[static_cast<size_t>(d)];
    const auto it = std::find(f.snap.node_ids.begin(), f.snap.node_ids.end(), node);
    ASSERT_NE(it, f.snap.node_ids.end());
    EXPECT_EQ(frame.dots.row(d),
              f.snap.surface[static_cast<size_t>(it - f.snap.node_ids.begin())].transpose());
    lost += frame.valid[static_cast<size_t>(d)] == 0;
    expect_lost += (m.nodes.row(node).head<2>() - Eigen::RowVector2d(0.5, 0.5)).norm() < 4;
  }
  EXPECT_EQ(lost, expect_lost);
  EXPECT_GE(lost, 1);  // the centre dot
  // With vision, the dots are the tracker's points and validity.
  session::SessionSnapshot tracked = f.snap;
  for (int k = 0; k < 31; ++k) {
    tracked.tracked.emplace_back(k, -k, 0.5 * k);
    tracked.tracked_valid.push_back(k != 7);
  }
  frame.update(tracked, false, false);
  ASSERT_EQ(frame.dots.rows(), 31);
  EXPECT_EQ(frame.dots.row(9), Eigen::RowVector3d(9, -9, 4.5));
  EXPECT_EQ(std::count(frame.valid.begin(), frame.valid.end(), 0), 1);
  EXPECT_EQ(frame.valid[7], 0);
  // Toggles off: the loop's own contact, proxy and force.
  EXPECT_EQ(tool.stylus, f.snap.stylus);
  EXPECT_EQ(tool.proxy, f.snap.proxy);
  EXPECT_EQ(tool.force_N, f.snap.force);
  EXPECT_TRUE(tool.contact);
}

TEST(ViewFrame, RoarkOracleAndPaperCollision) {
  Fixture f;
  ViewFrame frame(f.stage.model().mesh(), f.snap, f.scene);
  // Roark, clamped circular plate, central point load (paper eq. 4.1 at p = 0):
  // y = W a^2 / (16 pi D), D = E t^3 / (12 (1 - nu^2)).
  const double E = f.scene.material.E, nu = f.scene.material.nu, a = f.scene.membrane.radius,
               t = f.scene.membrane.thickness;
  const double D = E * t * t * t / (12 * (1 - nu * nu));
  f.snap.proxy = {0, 0, -0.6};
  const render::ToolState roark = frame.update(f.snap, false, true);
  EXPECT_NEAR(roark.force_N.z(), 16 * std::numbers::pi * D * 0.6 / (a * a), 1e-9);
  EXPECT_EQ(roark.force_N.head<2>(), Eigen::Vector2d::Zero());
  f.snap.contact = false;
  EXPECT_EQ(frame.update(f.snap, false, true).force_N, Eigen::Vector3d::Zero());

  // The paper's test: a stylus just under the dotted area is in contact, its proxy on the plane
  // of three of the 47 nodes close to it; one outside the membrane is not.
  // (5, 4) has dots (0, 0), (0, 10), (15, 0) nearest (pitch 15 x 10 mm), a triangle around it
  // (nearer the centre the three nearest are collinear: the paper's test finds nothing there).
  // Its height: 0.05 mm under the plane of those three dots (the load dents
  // the membrane, so the rest plane z = 0 would lie above them).
  frame.update(f.snap, false, false);
  std::vector<std::pair<double, Eigen::Index>> near;
  for (Eigen::Index d = 0; d < frame.dots.rows(); ++d)
    near.emplace_back((frame.dots.row(d).head<2>() - Eigen::RowVector2d(5, 4)).norm(), d);
  std::sort(near.begin(), near.end());
  const Eigen::Vector3d A = frame.dots.row(near[0].second), B = frame.dots.row(near[1].second),
                        C = frame.dots.row(near[2].second);
  const Eigen::Vector3d n = (B - A).cross(C - A);
  const double z = A.z() - (n.x() * (5 - A.x()) + n.y() * (4 - A.y())) / n.z();
  f.snap.stylus = {5, 4, z - 0.05};
  const render::ToolState in = frame.update(f.snap, true, false);
  EXPECT_TRUE(in.contact);
  // The projection of the stylus on that plane: 0.05 mm away along its normal.
  EXPECT_LT((in.proxy - f.snap.stylus).norm(), 0.05 + 1e-9);
  EXPECT_NEAR(in.proxy.z(), z, 0.05);
  f.snap.stylus = {80, 0, 0};
  const render::ToolState out = frame.update(f.snap, true, false);
  EXPECT_FALSE(out.contact);
  EXPECT_EQ(out.proxy, f.snap.stylus);
  EXPECT_EQ(out.force_N, f.snap.force);  // the force stays the loop's
}

}  // namespace
}  // namespace beatsim::session
