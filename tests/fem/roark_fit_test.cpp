// The fitted Roark estimate (fem/roark_fit.hpp). Exact recovery on deflections made by eq. 4.2
// itself is only a consistency check; the accuracy tests use deflections from Boggio's Green's
// function of the clamped disc (SOURCES.md 10, written out here, not fem/roark.cpp), integrated
// over a finite tip, with tracking noise.
#include "fem/roark_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "fem/force_estimator.hpp"

namespace beatsim::fem {
namespace {

const Plate kPaper{27.2, 0.45, 39.0, 1.6};

// The paper's 31 dots: the 15 x 10 mm grid points strictly inside the disc.
Eigen::MatrixX2d paper_dots() {
  std::vector<Eigen::Vector2d> v;
  for (int i = -2; i <= 2; ++i)
    for (int j = -3; j <= 3; ++j)
      if (Eigen::Vector2d(15.0 * i, 10.0 * j).norm() < 39.0) v.emplace_back(15.0 * i, 10.0 * j);
  Eigen::MatrixX2d m(static_cast<Eigen::Index>(v.size()), 2);
  for (std::size_t k = 0; k < v.size(); ++k) m.row(Eigen::Index(k)) = v[k].transpose();
  return m;
}

// Boggio's formula for m = n = 2 on the unit disc, scaled: w(x) = P a^2 / D G(x/a, xi/a),
// G(x, y) = (1/16 pi)[(1 - |x|^2)(1 - |y|^2) + |x - y|^2 ln(|x - y|^2 / (|x|^2 |y|^2 - 2 x.y + 1))].
double boggio(double P, const Eigen::Vector2d& xi, const Eigen::Vector2d& x, const Plate& plate) {
  const double D = plate.E * std::pow(plate.thickness, 3) / (12 * (1 - plate.nu * plate.nu));
  const Eigen::Vector2d u = x / plate.radius, v = xi / plate.radius;
  const double d2 = (u - v).squaredNorm();
  const double log_term =
      d2 > 0 ? d2 * std::log(d2 / (u.squaredNorm() * v.squaredNorm() - 2 * u.dot(v) + 1)) : 0;
  const double G = ((1 - u.squaredNorm()) * (1 - v.squaredNorm()) + log_term) / (16 * std::numbers::pi);
  return P * plate.radius * plate.radius / D * G;
}

// A load P spread uniformly over a tip of radius r0 at c (midpoint rule on a polar grid).
Eigen::VectorXd finite_tip_deflections(double P, const Eigen::Vector2d& c, double r0,
                                       const Eigen::MatrixX2d& dots, const Plate& plate) {
  constexpr int nr = 8, nt = 24;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(dots.rows());
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < nt; ++j) {
      const double r = r0 * (i + 0.5) / nr, th = 2 * std::numbers::pi * (j + 0.5) / nt;
      const double share = P * (2 * r * (r0 / nr)) / (r0 * r0) / nt;  // area fraction of the cell
      const Eigen::Vector2d xi = c + r * Eigen::Vector2d(std::cos(th), std::sin(th));
      for (Eigen::Index k = 0; k < dots.rows(); ++k)
        w(k) += boggio(share, xi, dots.row(k).transpose(), plate);
    }
  return w;
}

Eigen::Vector2d random_load(std::mt19937& rng, const Eigen::MatrixX2d& dots) {
  std::uniform_real_distribution<double> u(-30, 30);
  while (true) {
    const Eigen::Vector2d q(u(rng), u(rng));
    if (q.norm() < 34 && inside_convex_hull(dots, q)) return q;
  }
}

TEST(RoarkFit, ConsistencyRecoversLoadsMadeByEq42Itself) {
  const Eigen::MatrixX2d dots = paper_dots();
  ASSERT_EQ(dots.rows(), 31);
  std::mt19937 rng(11);
  for (int n = 0; n < 40; ++n) {
    const Eigen::Vector2d q = random_load(rng, dots);
    const double W = 0.5 + 3.0 * n / 40.0;
    Eigen::VectorXd y(dots.rows());
    for (Eigen::Index k = 0; k < y.size(); ++k)
      y(k) = roark_deflection(W, q, dots.row(k).transpose(), kPaper);
    const RoarkFit f = fit_roark(dots, y, {}, kPaper);
    ASSERT_TRUE(f.ok) << f.flag << " at " << q.transpose();
    EXPECT_NEAR(f.force, W, 1e-6 * W) << q.transpose();
    EXPECT_LT((f.location - q).norm(), 1e-4) << q.transpose() << " -> " << f.location.transpose();
    EXPECT_LT(f.rms_residual_mm, 1e-8);
  }
}

TEST(RoarkFit, FiniteTipFromBoggiosFormulaWithNoiseOverRandomLoads) {
  const Eigen::MatrixX2d dots = paper_dots();
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0, 0.005);  // 5 um tracking noise
  double worst_force = 0, worst_location = 0, worst_single = 0;
  Eigen::Vector2d worst_at = Eigen::Vector2d::Zero();
  double sum2 = 0;
  for (int n = 0; n < 40; ++n) {
    const Eigen::Vector2d q = random_load(rng, dots);
    const double W = 2.0;  // about 1-3 mm deflection on the paper's membrane
    Eigen::VectorXd y = finite_tip_deflections(W, q, 1.5, dots, kPaper);
    for (Eigen::Index k = 0; k < y.size(); ++k) y(k) += noise(rng);
    const RoarkFit f = fit_roark(dots, y, {}, kPaper);
    ASSERT_TRUE(f.ok) << f.flag << " at " << q.transpose();
    if (std::abs(f.force - W) / W > worst_force) worst_at = q;
    worst_force = std::max(worst_force, std::abs(f.force - W) / W);
    sum2 += std::pow(f.force / W - 1, 2);
    worst_location = std::max(worst_location, (f.location - q).norm());
    // The paper's single-node Roark at the true load, for comparison.
    Eigen::MatrixX3d d = Eigen::MatrixX3d::Zero(dots.rows(), 3);
    d.col(2) = -y;
    worst_single = std::max(worst_single, std::abs(roark_force_from_tracks(dots, d, {}, q, kPaper) - W) / W);
  }
  std::printf(
      "finite tip (r0 = 1.5 mm, 5 um noise), 40 random loads: fitted Roark force error RMS %.3f %%, worst "
      "%.3f %%, "
      "worst location error %.3f mm; single-node Roark at the true load worst %.3f %%; worst force at "
      "(%.2f, %.2f)\n",
      100 * std::sqrt(sum2 / 40), 100 * worst_force, worst_location, 100 * worst_single, worst_at.x(),
      worst_at.y());
  // A point load fitted to a patch load: the dots nearest a load inside the patch, and loads near
  // the hull's edge (few dots beyond them), trade location for force.
  EXPECT_LT(std::sqrt(sum2 / 40), 0.02);
  EXPECT_LT(worst_force, 0.05);
  EXPECT_LT(worst_location, 0.4);
}

TEST(RoarkFit, InvalidDotsAreIgnored) {
  const Eigen::MatrixX2d dots = paper_dots();
  const Eigen::Vector2d q(6, -4);
  Eigen::VectorXd y = finite_tip_deflections(1.5, q, 1.5, dots, kPaper);
  const RoarkFit clean = fit_roark(dots, y, {}, kPaper);
  std::vector<std::uint8_t> valid(std::size_t(dots.rows()), 1);
  for (int k : {0, 7, 15, 16, 30}) {  // one of them the dot under the load's neighbourhood
    valid[std::size_t(k)] = 0;
    y(k) = k == 15 ? std::nan("") : 5.0;  // lost dots carry garbage
  }
  const RoarkFit masked = fit_roark(dots, y, valid, kPaper);
  ASSERT_TRUE(clean.ok && masked.ok) << masked.flag;
  EXPECT_EQ(masked.used_dots, 26);
  EXPECT_NEAR(masked.force, clean.force, 0.01 * clean.force);
  EXPECT_LT((masked.location - clean.location).norm(), 0.2);
  // Unmasked garbage is not invisible: the fit gets worse and says so through its misfit.
  y(15) = 5.0;
  const RoarkFit unmasked = fit_roark(dots, y, {}, kPaper);
  EXPECT_GT(unmasked.relative_misfit, 10 * masked.relative_misfit);
}

TEST(RoarkFit, FlagsWhatItCannotFit) {
  const Eigen::MatrixX2d dots = paper_dots();
  Eigen::VectorXd y = finite_tip_deflections(1.0, {0, 0}, 1.5, dots, kPaper);
  std::vector<std::uint8_t> three(std::size_t(dots.rows()), 0);
  three[0] = three[1] = three[2] = 1;
  EXPECT_FALSE(fit_roark(dots, y, three, kPaper).ok);
  EXPECT_FALSE(fit_roark(dots, Eigen::VectorXd::Zero(dots.rows()), {}, kPaper).ok);
  // A load beyond the outermost dots (r = 36 mm on the x axis, the hull ends at x = 30).
  const Eigen::Vector2d out(36, 0);
  Eigen::VectorXd yo(dots.rows());
  for (Eigen::Index k = 0; k < yo.size(); ++k) yo(k) = boggio(1.0, out, dots.row(k).transpose(), kPaper);
  const RoarkFit f = fit_roark(dots, yo, {}, kPaper);
  EXPECT_FALSE(f.inside_hull);
  EXPECT_FALSE(f.ok);
  EXPECT_FALSE(f.flag.empty());
  EXPECT_THROW(fit_roark(dots, Eigen::VectorXd::Zero(3), {}, kPaper), std::invalid_argument);
  EXPECT_THROW(fit_roark_to_tracks(dots, Eigen::MatrixX3d::Zero(3, 3), {}, kPaper), std::invalid_argument);
}

TEST(RoarkFit, ConvexHull) {
  Eigen::MatrixX2d square(5, 2);
  square << 0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5;
  EXPECT_TRUE(inside_convex_hull(square, {0.2, 0.9}));
  EXPECT_FALSE(inside_convex_hull(square, {1.2, 0.5}));
  EXPECT_TRUE(inside_convex_hull(square, {1.2, 0.5}, 0.25));
  EXPECT_FALSE(inside_convex_hull(Eigen::MatrixX2d(0, 2), {0, 0}, 1.0));
}

}  // namespace
}  // namespace beatsim::fem
