// Collision: the spatial-grid closest point against brute force, the god-object proxy, and
// configurations where the paper's angle-sum test (section 4.2) misses a contact or reports a
// false one while the robust default does not.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "haptic/collision.hpp"
#include "haptic/collision_paper.hpp"
#include "tests/haptic/test_surfaces.hpp"

namespace beatsim::haptic {
namespace {

TEST(Surface, GridClosestPointMatchesBruteForceOnABump) {
  const Surface s = test::grid_surface(
      16, 12, 2.5, [](double x, double y) { return 6 * std::exp(-(x * x + y * y) / 60.0); });
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-25, 25), Z(-5, 12);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d x(U(rng), U(rng), Z(rng));
    double best = 1e300;
    for (const auto& t : s.triangles) {
      Eigen::Vector3d w;
      const Eigen::Vector3d p =
          closest_point_on_triangle(x, s.positions[t[0]], s.positions[t[1]], s.positions[t[2]], w);
      best = std::min(best, (x - p).norm());
    }
    const SurfacePoint q = closest_point(s, x, 1e9);
    ASSERT_GE(q.triangle, 0);
    EXPECT_NEAR((x - q.point).norm(), best, 1e-9) << "trial " << trial;
    EXPECT_NEAR(q.bary.sum(), 1, 1e-12);
  }
}

TEST(Surface, RejectsBadTriangles) {
  std::vector<Eigen::Vector3d> P{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(make_surface(P, {{0, 1, 5}}), std::invalid_argument);
  EXPECT_THROW(make_surface(P, {{0, 1, 1}}), std::invalid_argument);
}

TEST(GodObject, StaysOnTheSurfaceAndSlides) {
  const Surface s = test::plane();
  GodObject g;
  g.update(s, {1, 1, 5});
  EXPECT_FALSE(g.contact().active);
  // Press 3 mm in, then slide sideways below the surface: the proxy follows on z = 0.
  for (int i = 0; i <= 30; ++i) g.update(s, {1, 1, 5 - 8.0 * i / 30});
  ASSERT_TRUE(g.contact().active);
  EXPECT_NEAR(g.contact().depth, 3, 1e-9);
  for (int i = 0; i <= 100; ++i) g.update(s, {1 + 0.1 * i, 1 - 0.05 * i, -3});
  ASSERT_TRUE(g.contact().active);
  EXPECT_NEAR(g.contact().proxy.z(), 0, 1e-9);
  EXPECT_NEAR(g.contact().proxy.x(), 11, 1e-9);
  EXPECT_NEAR(g.contact().proxy.y(), -4, 1e-9);
  g.update(s, {11, -4, 0.5});
  EXPECT_FALSE(g.contact().active);
}

TEST(GodObject, DoesNotPopThroughAThinFold) {
  // Two sheets 1 mm apart: z = 0 (normal +z) and z = -1 (normal -z, its free side is below).
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> F;
  for (double z : {0.0, -1.0}) {
    const int b = static_cast<int>(P.size());
    P.insert(P.end(), {{-10, -10, z}, {10, -10, z}, {10, 10, z}, {-10, 10, z}});
    if (z == 0) {
      F.insert(F.end(), {{b, b + 1, b + 2}, {b, b + 2, b + 3}});
    } else {
      F.insert(F.end(), {{b, b + 2, b + 1}, {b, b + 3, b + 2}});
    }
  }
  const Surface s = make_surface(P, F);
  GodObject g;
  for (int i = 0; i <= 40; ++i) g.update(s, {0, 0, 2 - 6.0 * i / 40});  // to 4 mm below the top
  ASSERT_TRUE(g.contact().active);
  EXPECT_NEAR(g.contact().proxy.z(), 0, 1e-12);
  EXPECT_NEAR(g.contact().depth, 4, 1e-12);
  // Plain signed closest point would now say "in front of the lower sheet": popped through.
  const SurfacePoint q = closest_point(s, {0, 0, -4}, 1e9);
  EXPECT_NEAR(q.point.z(), -1, 1e-12);
  EXPECT_GT(q.signed_distance, 0);
}

TEST(GodObject, FastStrokeThroughTheSurfaceIsCaught) {
  const Surface s = test::plane();
  GodObject g;
  g.update(s, {2, 2, 4});
  g.update(s, {2, 2, -4});  // 8 mm in one tick: beyond entry_depth, caught by the crossing test
  EXPECT_TRUE(g.contact().active);
  EXPECT_NEAR(g.contact().depth, 4, 1e-12);
}

// The paper's 47-node layout on a flat membrane: 31 dots on the 15 x 10 mm grid, 16 rim nodes.
std::vector<Eigen::Vector3d> paper_nodes() {
  std::vector<Eigen::Vector3d> n;
  for (int j = -3; j <= 3; ++j)
    for (int i = -2; i <= 2; ++i) {
      const double x = 15.0 * i, y = 10.0 * j;
      if (x * x + y * y < 39.0 * 39.0) n.emplace_back(x, y, 0);
    }
  for (int k = 0; k < 16; ++k) {
    const double th = 2 * std::numbers::pi * k / 16;
    n.emplace_back(39 * std::cos(th), 39 * std::sin(th), 0);
  }
  return n;
}

TEST(PaperCollision, LayoutHas47Nodes) { EXPECT_EQ(paper_nodes().size(), 47u); }

TEST(PaperCollision, DetectsAStylusOnTheSurfaceInsideTheNearestTriangle) {
  const auto nodes = paper_nodes();
  std::vector<Eigen::Vector3d> forces(nodes.size(), Eigen::Vector3d(0, 0, 1));
  // On the segment between the nearest dots the nearest three enclose the point.
  const PaperContact c = paper_collision(nodes, forces, {3, 2, 0}, 0.05);
  EXPECT_TRUE(c.contact) << c.angle_sum;
  EXPECT_NEAR(c.force.z(), 1, 1e-12);  // interpolating a uniform field gives it back
}

TEST(PaperCollision, MissesADeepContactTheProxyKeeps) {
  const auto nodes = paper_nodes();
  const double eps = 0.05;
  // A 3 mm press between dots: the paper's test loses the contact (angle sum well below 2 pi).
  const Eigen::Vector3d x(5, 3, -3);
  const PaperContact c = paper_collision(nodes, {}, x, eps);
  EXPECT_FALSE(c.contact) << c.angle_sum;
  const Surface s = test::plane(16, 5.0);
  GodObject g;
  for (int i = 0; i <= 20; ++i) g.update(s, {5, 3, 2 - 5.0 * i / 20});
  EXPECT_TRUE(g.contact().active);
  EXPECT_NEAR(g.contact().depth, 3, 1e-9);
}

TEST(PaperCollision, ReportsAFalseContactAboveTheSurface) {
  const auto nodes = paper_nodes();
  // 0.5 mm above the membrane, not touching: the angle sum is still within 2 pi +- eps.
  const Eigen::Vector3d x(5, 3, 0.5);
  const PaperContact c = paper_collision(nodes, {}, x, 0.05);
  EXPECT_TRUE(c.contact) << c.angle_sum;
  const Surface s = test::plane(16, 5.0);
  GodObject g;
  for (int i = 0; i <= 20; ++i) g.update(s, {5, 3, 5 - 4.5 * i / 20});
  EXPECT_FALSE(g.contact().active);
}

TEST(PaperCollision, MissesContactsOnTheSurfaceWhereTheNearestThreeDoNotEnclose) {
  // Stylus exactly on the flat membrane, just touching (0.2 mm in), over a grid of points: the
  // paper's test fails wherever the three nearest nodes do not enclose the point; the proxy never.
  const auto nodes = paper_nodes();
  const Surface s = test::grid_surface(40, 40, 2.0, [](double, double) { return 0.0; });
  int total = 0, paper_misses = 0, proxy_misses = 0;
  for (double x = -36; x <= 36; x += 1.5)
    for (double y = -36; y <= 36; y += 1.5) {
      if (x * x + y * y > 36.0 * 36.0) continue;
      ++total;
      if (!paper_collision(nodes, {}, {x, y, -0.2}, 0.05).contact) ++paper_misses;
      GodObject g;
      g.update(s, {x, y, 1});
      g.update(s, {x, y, -0.2});
      if (!g.contact().active) ++proxy_misses;
    }
  RecordProperty("paper_miss_fraction", std::to_string(1.0 * paper_misses / total));
  std::printf("paper test misses %d of %d on-surface contacts\n", paper_misses, total);
  EXPECT_GT(paper_misses, total / 20);
  EXPECT_EQ(proxy_misses, 0);
}

}  // namespace
}  // namespace beatsim::haptic
