#include "fem/roark.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace beatsim::fem {
namespace {

const Plate kPaper{27.2, 0.45, 39.0, 1.6};

Eigen::Vector2d random_point(std::mt19937& rng, double radius) {
  std::uniform_real_distribution<double> u(-1, 1);
  while (true) {
    Eigen::Vector2d p(u(rng), u(rng));
    if (p.norm() < 0.98) return radius * p;
  }
}

TEST(Roark, Eq42AtTheLoadPointEqualsEq41) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d q = random_point(rng, kPaper.radius);
    const double at_load = roark_deflection(2.0, q, q, kPaper);
    EXPECT_NEAR(at_load, roark_deflection_at_load(2.0, q.norm(), kPaper), 1e-12 * at_load);
    // Approaching the load point is continuous too (r1 ln r1 -> 0).
    const Eigen::Vector2d near = q + Eigen::Vector2d(1e-7, -1e-7);
    EXPECT_NEAR(roark_deflection(2.0, q, near, kPaper), at_load, 1e-6 * at_load);
  }
}

TEST(Roark, ZeroOnTheRim) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d q = random_point(rng, kPaper.radius);
    const double angle = 2 * std::numbers::pi * i / 100.0;
    const Eigen::Vector2d rim = kPaper.radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    EXPECT_NEAR(roark_deflection(1.0, q, rim, kPaper), 0.0, 1e-12);
  }
  EXPECT_NEAR(roark_deflection_at_load(1.0, kPaper.radius, kPaper), 0.0, 1e-15);
}

TEST(Roark, MaxwellBettiReciprocity) {
  std::mt19937 rng(3);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d s = random_point(rng, kPaper.radius);
    const Eigen::Vector2d q = random_point(rng, kPaper.radius);
    const double a = roark_deflection(1.0, q, s, kPaper);
    const double b = roark_deflection(1.0, s, q, kPaper);
    EXPECT_NEAR(a, b, 1e-10 * std::max(std::abs(a), 1e-6)) << "s=" << s.transpose() << " q=" << q.transpose();
  }
}

TEST(Roark, CentralLoadIsTheClassicalPlateResult) {
  const double D = kPaper.E * std::pow(kPaper.thickness, 3) / (12 * (1 - kPaper.nu * kPaper.nu));
  EXPECT_NEAR(flexural_rigidity(kPaper), D, 1e-12 * D);
  const double W = 1.3;
  const double expected = W * kPaper.radius * kPaper.radius / (16 * std::numbers::pi * D);
  EXPECT_NEAR(roark_center_deflection(W, kPaper), expected, 1e-12 * expected);
  EXPECT_NEAR(roark_deflection_at_load(W, 0.0, kPaper), expected, 1e-12 * expected);
  EXPECT_NEAR(roark_deflection(W, {0, 0}, {0, 0}, kPaper), expected, 1e-12 * expected);
}

TEST(Roark, CentralLoadProfileMatchesTheAxisymmetricSolution) {
  // w(r) = P/(16 pi D) [a^2 - r^2 + 2 r^2 ln(r/a)], an independent closed form (SOURCES.md 10).
  const double D = flexural_rigidity(kPaper);
  const double a = kPaper.radius;
  for (double r = 1; r < a; r += 2.5) {
    const double w = 1.0 / (16 * std::numbers::pi * D) * (a * a - r * r + 2 * r * r * std::log(r / a));
    EXPECT_NEAR(roark_deflection(1.0, {0, 0}, {r * 0.6, r * 0.8}, kPaper), w, 1e-12 * std::abs(w) + 1e-15);
  }
}

TEST(Roark, EccentricLoadMatchesBoggioGreensFunction) {
  // Boggio's Green's function of the clamped unit disc (SOURCES.md 10), independent of eq. 4.2's form.
  const double D = flexural_rigidity(kPaper);
  const double a = kPaper.radius;
  std::mt19937 rng(4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d x = random_point(rng, a) / a;
    const Eigen::Vector2d y = random_point(rng, a) / a;
    const double d2 = (x - y).squaredNorm();
    const double g = ((1 - x.squaredNorm()) * (1 - y.squaredNorm()) +
                      d2 * std::log(d2 / (x.squaredNorm() * y.squaredNorm() - 2 * x.dot(y) + 1))) /
                     (16 * std::numbers::pi);
    const double w = a * a / D * g;
    // Both forms cancel near the rim, so the tolerance is relative to the deflection scale.
    EXPECT_NEAR(roark_deflection(1.0, y * a, x * a, kPaper), w, 1e-10 * roark_center_deflection(1.0, kPaper));
  }
}

TEST(Roark, ForceFromDeflectionInvertsDeflectionFromForce) {
  for (double p : {0.0, 5.0, 10.0, 20.0, 30.0}) {
    for (double W : {0.1, 1.0, 7.5}) {
      const double y = roark_deflection_at_load(W, p, kPaper);
      EXPECT_NEAR(roark_force_from_deflection(y, p, kPaper), W, 1e-12 * W);
      const Eigen::Vector2d q(p, 0), s(-3, 4);
      EXPECT_NEAR(roark_force_from_deflection(roark_deflection(W, q, s, kPaper), q, s, kPaper), W, 1e-10 * W);
    }
  }
  EXPECT_THROW(roark_force_from_deflection(1.0, kPaper.radius, kPaper), std::domain_error);
}

TEST(Roark, StifferOffCentre) {
  // The same load deflects less as it moves towards the clamped rim.
  double last = roark_deflection_at_load(1, 0, kPaper);
  for (double p = 2; p < 39; p += 2) {
    const double y = roark_deflection_at_load(1, p, kPaper);
    EXPECT_LT(y, last);
    last = y;
  }
}

}  // namespace
}  // namespace beatsim::fem
