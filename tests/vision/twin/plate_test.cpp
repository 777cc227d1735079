// The twin's own clamped-plate closed forms (vision/twin/plate.hpp) against fem/roark, the
// estimator side's oracle: the same equations written twice on purpose, so each can catch the
// other. Also properties of the world's field that neither copy can fake: reciprocity, a zero
// rim, the load point at the requested depth.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fem/roark.hpp"
#include "vision/twin/plate.hpp"

namespace beatsim::vision {
namespace {

Eigen::Vector2d random_point(std::mt19937& rng, double radius) {
  std::uniform_real_distribution<double> u(-1, 1);
  while (true) {
    const Eigen::Vector2d p(u(rng) * radius, u(rng) * radius);
    if (p.norm() < radius) return p;
  }
}

TEST(TwinPlate, MatchesFemRoarkOnRandomPairs) {
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    std::uniform_real_distribution<double> E(5, 50), nu(0.2, 0.49), a(20, 60), t(0.5, 3), W(0.1, 5);
    const ClampedPlate plate{E(rng), nu(rng), a(rng), t(rng)};
    const fem::Plate oracle{plate.E, plate.nu, plate.radius, plate.thickness};
    const Eigen::Vector2d q = random_point(rng, plate.radius), s = random_point(rng, plate.radius);
    const double w = W(rng);
    const double expected = fem::roark_deflection(w, q, s, oracle);
    EXPECT_NEAR(plate_deflection(plate, w, q, s), expected, 1e-12 * std::abs(expected) + 1e-15);
    const double at_load = fem::roark_deflection_at_load(w, q.norm(), oracle);
    EXPECT_NEAR(plate_deflection_at_load(plate, w, q.norm()), at_load, 1e-12 * at_load);
    // Eq. 4.2 at the load point is eq. 4.1.
    EXPECT_NEAR(plate_deflection(plate, w, q, q), at_load, 1e-9 * at_load);
  }
}

TEST(TwinPlate, GreensFunctionIsReciprocalAndZeroAtTheRim) {
  std::mt19937 rng(5);
  const ClampedPlate plate;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector2d q = random_point(rng, plate.radius), s = random_point(rng, plate.radius);
    const double w_qs = plate_deflection(plate, 1.0, q, s), w_sq = plate_deflection(plate, 1.0, s, q);
    EXPECT_NEAR(w_qs, w_sq, 1e-10 * std::abs(w_qs) + 1e-14);
    EXPECT_GT(w_qs, 0);
    const double th = std::uniform_real_distribution<double>(0, 6.283)(rng);
    const Eigen::Vector2d rim = plate.radius * Eigen::Vector2d(std::cos(th), std::sin(th));
    EXPECT_NEAR(plate_deflection(plate, 1.0, q, rim), 0, 1e-12);
  }
}

TEST(TwinPlate, PointLoadFieldSinksTheLoadPointByTheDepth) {
  const ClampedPlate plate;
  const Eigen::Vector2d q(15, -5);
  for (bool in_plane : {false, true}) {
    const DisplacementField f = point_load_field(plate, 2.5, q, in_plane);
    ASSERT_TRUE(f);
    EXPECT_NEAR(f(q.x(), q.y()).z(), -2.5, 1e-9);
    EXPECT_NEAR(f(0.999 * plate.radius, 0).norm(), 0, 1e-3);
    if (!in_plane) {
      EXPECT_EQ(f(3, 4).head<2>().norm(), 0);
    }
  }
  // The top face tilts with the normal: pushed down at the centre, it slides towards the load.
  const DisplacementField f = point_load_field(plate, 2.5, Eigen::Vector2d::Zero(), true);
  EXPECT_LT(f(10, 0).x(), 0);
  EXPECT_GT(f(-10, 0).x(), 0);
  EXPECT_FALSE(point_load_field(plate, 0, q, true));
  EXPECT_THROW(point_load_field(plate, 1, Eigen::Vector2d(plate.radius, 0), true), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::vision
