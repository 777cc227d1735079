#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "fem/force_estimator.hpp"
#include "fem/indenter.hpp"
#include "fem/surface.hpp"
#include "fem/vision_driven.hpp"
#include "tests/fem/test_meshes.hpp"

namespace beatsim::fem {
namespace {

const mesh::Material kRubber{27.2, 0.45};

mesh::TetMesh disc() { return test::make_quadratic(test::disc_mesh(39, 1.6, 8, 1)); }

TEST(Surface, PressurePatchLoadSumsToTheTotalOverThePatchArea) {
  const mesh::TetMesh m = disc();
  double area = 0;
  const Eigen::VectorXd f = pressure_patch_load(m, m.node_sets.at("top"), {0, 0}, 39, 2.5, {0, 0, -1}, &area);
  EXPECT_NEAR(area, 0.5 * 48 * 39 * 39 * std::sin(2 * std::numbers::pi / 48),
              1e-9 * area);  // outer ring polygon
  double fz = 0;
  for (int n = 0; n < m.node_count(); ++n) fz += f(3 * n + 2);
  EXPECT_NEAR(fz, -2.5, 1e-12);
  EXPECT_THROW(pressure_patch_load(m, m.node_sets.at("top"), {100, 0}, 1, 1, {0, 0, -1}),
               std::invalid_argument);
}

TEST(Surface, DisplacementAtInterpolatesAQuadraticField) {
  const mesh::TetMesh m = test::make_quadratic(test::box_mesh(2, 2, 2));
  Eigen::VectorXd u(3 * m.node_count());
  auto field = [](const Eigen::Vector3d& x) { return Eigen::Vector3d(x(0) * x(1), x(2) * x(2), 1 + x(0)); };
  for (int n = 0; n < m.node_count(); ++n) u.segment<3>(3 * n) = field(m.nodes.row(n).transpose());
  const Eigen::Vector3d x(0.3, 0.71, 0.45);
  EXPECT_LT((displacement_at(m, u, x) - field(x)).norm(), 1e-12);
  EXPECT_THROW(displacement_at(m, u, Eigen::Vector3d(3, 0, 0)), std::invalid_argument);
}

TEST(Indenter, RigidTipIsStifferThanThePressurePatchAndStifferOffCentre) {
  const mesh::TetMesh m = disc();
  const IndenterStiffness c = indenter_stiffness(m, kRubber, {0, 0}, 1.5 * 39 / 8);
  EXPECT_GT(c.pressure, 0);
  EXPECT_GT(c.rigid_tip, c.pressure);
  EXPECT_GT(c.tip_nodes, 1);
}

// Prescribing the loaded solution at every loaded node reproduces it, and the tracked nodes'
// reactions are exactly the applied load.
// Float unit responses (VisionDrivenOptions::single_precision): storing U and R in float rounds
// each entry by 2^-24 and the float product adds at most n 2^-24 |U||u| (Higham, Accuracy and
// Stability of Numerical Algorithms, 2002, eq. 3.11) with n = 3|T| terms, so with |T| <= 40 and
// |U||u| within 10x of |U u| (mild cancellation) a frame stays within 1e-4 relative of the double
// solve; measured 1.1e-7 here, 1e-7 (field) and 1.8e-7 (force) on the default membrane
// (fem_bench). Tracking noise is 0.015 mm on ~1 mm, 1e-2 relative.
constexpr double kFloatTolerance = 1e-4;

class VisionDrivenPrecision : public ::testing::TestWithParam<bool> {};

TEST_P(VisionDrivenPrecision, ReproducesALoadedSolutionAndItsForce) {
  const bool single = GetParam();
  const double tol_u = single ? kFloatTolerance : 1e-9, tol_f = single ? kFloatTolerance : 1e-8;
  const mesh::TetMesh m = disc();
  const auto& top = m.node_sets.at("top");
  const FemModel loaded(m, kRubber, Constraints{}.clamp(m.node_sets.at("clamp")));
  const Eigen::VectorXd f = pressure_patch_load(m, top, {10, 5}, 6, 3.0, {0, 0, -1});
  FemState s = loaded.make_state();
  loaded.solve(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(loaded.constrained_dofs().size())), f, s);
  std::vector<int> tracked;
  for (int n = 0; n < m.node_count(); ++n)
    if (f.segment<3>(3 * n).norm() > 0) tracked.push_back(n);
  ASSERT_LE(tracked.size(), 40u);
  VisionDrivenOptions o;
  o.single_precision = single;
  VisionDrivenSolver vd(m, kRubber, m.node_sets.at("clamp"), tracked, o);
  ASSERT_TRUE(vd.uses_superposition());
  Eigen::MatrixX3d d(static_cast<Eigen::Index>(tracked.size()), 3);
  for (std::size_t k = 0; k < tracked.size(); ++k)
    d.row(static_cast<Eigen::Index>(k)) = s.u.segment<3>(3 * tracked[k]);
  const VisionFrame& r = vd.frame(d);
  ASSERT_TRUE(r.ok) << r.flag;
  EXPECT_LT((vd.state().u - s.u).norm(), tol_u * s.u.norm());
  EXPECT_NEAR(r.total_force.z(), -3.0, 3.0 * tol_f);
  EXPECT_NEAR(r.total_force.head<2>().norm(), 0, 3.0 * tol_f);
  for (std::size_t k = 0; k < tracked.size(); ++k)
    EXPECT_LT((vd.reaction(static_cast<int>(k)) - f.segment<3>(3 * tracked[k])).norm(), 3.0 * tol_f);
}

TEST_P(VisionDrivenPrecision, SuperpositionOfUnitResponsesEqualsTheSparseSolve) {
  const bool single = GetParam();
  const double tol = single ? kFloatTolerance : 1e-9;
  const mesh::TetMesh m = disc();
  std::vector<int> tracked;
  for (int n : m.node_sets.at("top"))
    if (m.nodes.row(n).head<2>().norm() < 25 && n % 5 == 0 && tracked.size() < 10) tracked.push_back(n);
  VisionDrivenOptions a, b;
  a.method = FrameMethod::sparse_solve;
  b.method = FrameMethod::superposition;
  b.single_precision = single;
  VisionDrivenSolver sa(m, kRubber, m.node_sets.at("clamp"), tracked, a),
      sb(m, kRubber, m.node_sets.at("clamp"), tracked, b);
  EXPECT_FALSE(sa.uses_superposition());
  EXPECT_TRUE(sb.uses_superposition());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  double worst = 0;
  for (int f = 0; f < 3; ++f) {
    Eigen::MatrixX3d d(static_cast<Eigen::Index>(tracked.size()), 3);
    for (Eigen::Index k = 0; k < d.rows(); ++k) d.row(k) << U(rng), U(rng), U(rng);
    ASSERT_TRUE(sa.frame(d).ok);
    ASSERT_TRUE(sb.frame(d).ok);
    const double eu = (sa.state().u - sb.state().u).norm() / sa.state().u.norm();
    worst = std::max(worst, eu);
    EXPECT_LT(eu, tol);
    EXPECT_LT((sa.state().reaction - sb.state().reaction).norm(), tol * sa.state().reaction.norm());
    EXPECT_LT((sa.frame(d).total_force - sb.frame(d).total_force).norm(),
              tol * (1 + sa.frame(d).total_force.norm()));
  }
  // Float storage does round: a result identical to the double solve would mean it was not used.
  if (single) {
    EXPECT_GT(worst, 1e-12);
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_relative_difference", text);
}

INSTANTIATE_TEST_SUITE_P(DoubleAndFloat, VisionDrivenPrecision, ::testing::Bool(),
                         [](const auto& p) { return p.param ? "float" : "double"; });

// Six top nodes within 20 mm of the centre: the tracked set of the bad-frame tests.
std::vector<int> six_tracked_near_centre(const mesh::TetMesh& m) {
  std::vector<int> tracked;
  for (int n : m.node_sets.at("top"))
    if (m.nodes.row(n).head<2>().norm() < 20 && tracked.size() < 6) tracked.push_back(n);
  return tracked;
}

TEST(VisionDriven, FlagsBadFramesAndKeepsTheLastGoodState) {
  const mesh::TetMesh m = test::disc_mesh(39, 1.6, 6, 1);
  const std::vector<int> tracked = six_tracked_near_centre(m);
  VisionDrivenOptions opt;
  opt.max_jump = 1.0;
  VisionDrivenSolver vd(m, kRubber, m.node_sets.at("clamp"), tracked, opt);
  Eigen::MatrixX3d d = Eigen::MatrixX3d::Zero(6, 3);
  d.col(2).setConstant(-0.5);
  ASSERT_TRUE(vd.frame(d).ok);
  const Eigen::VectorXd good = vd.state().u;
  const auto seq = vd.state().sequence;

  Eigen::MatrixX3d bad = d;
  bad(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(vd.frame(bad).ok);
  EXPECT_NE(vd.frame(bad).flag.find("non-finite"), std::string::npos);
  bad = d;
  bad(3, 2) = -2.0;  // a 1.5 mm jump
  EXPECT_FALSE(vd.frame(bad).ok);
  EXPECT_NE(vd.frame(bad).flag.find("jump"), std::string::npos);
  EXPECT_EQ(vd.state().u, good);
  EXPECT_EQ(vd.state().sequence, seq);
  EXPECT_TRUE(vd.state().u.allFinite());

  // An invalid (lost) node holds its last good value, even when its entry is NaN.
  bad = d;
  bad(1, 0) = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::uint8_t> valid(6, 1);
  valid[1] = 0;
  const VisionFrame& r = vd.frame(bad, valid);
  EXPECT_TRUE(r.ok) << r.flag;
  EXPECT_EQ(r.held, 1);
  EXPECT_LT((vd.state().u - good).norm(), 1e-12 * good.norm());
  EXPECT_THROW(VisionDrivenSolver(m, kRubber, m.node_sets.at("clamp"), {m.node_sets.at("clamp")[0]}),
               std::invalid_argument);
}

// A jump is flagged, but a jump that stays (reanchor_frames frames agreeing with each other) is
// believed: the track re-anchors there instead of staying flagged until it comes back.
TEST(VisionDriven, ReanchorsAfterAPersistentJumpAndRejectsOutliers) {
  const mesh::TetMesh m = test::disc_mesh(39, 1.6, 6, 1);
  const std::vector<int> tracked = six_tracked_near_centre(m);
  VisionDrivenOptions opt;
  opt.max_jump = 1.0;
  opt.reanchor_frames = 3;
  VisionDrivenSolver vd(m, kRubber, m.node_sets.at("clamp"), tracked, opt);
  Eigen::MatrixX3d d = Eigen::MatrixX3d::Zero(6, 3);
  d.col(2).setConstant(-0.5);
  ASSERT_TRUE(vd.frame(d).ok);
  // A single outlier frame is flagged; the next frame, back near the last good one, is accepted.
  Eigen::MatrixX3d out = d;
  out(2, 2) = -3.0;
  EXPECT_FALSE(vd.frame(out).ok);
  EXPECT_TRUE(vd.frame(d).ok);
  // A step that persists: flagged twice, accepted (re-anchored) on the third consistent frame.
  Eigen::MatrixX3d step = d;
  step.col(2).setConstant(-2.0);
  EXPECT_FALSE(vd.frame(step).ok);
  step(0, 2) = -2.1;  // small motion after the step: still consistent with the frame before
  const VisionFrame& second = vd.frame(step);
  EXPECT_FALSE(second.ok);
  EXPECT_NE(second.flag.find("2 of 3"), std::string::npos) << second.flag;
  const VisionFrame& third = vd.frame(step);
  EXPECT_TRUE(third.ok) << third.flag;
  EXPECT_TRUE(third.reanchored);
  EXPECT_NEAR(vd.state().u(3 * tracked[1] + 2), -2.0, 1e-12);
  // Later frames near the new place are good (not sticky), without re-anchoring.
  step(1, 2) = -1.9;
  EXPECT_TRUE(vd.frame(step).ok);
  EXPECT_FALSE(vd.frame(step).reanchored);
  // Jumps that disagree with each other (noise bursts) never re-anchor.
  for (int k = 0; k < 6; ++k) {
    Eigen::MatrixX3d burst = step;
    burst(3, 2) = (k % 2 == 0) ? -5.0 : 1.0;
    EXPECT_FALSE(vd.frame(burst).ok) << "burst frame " << k;
  }
  EXPECT_NEAR(vd.state().u(3 * tracked[3] + 2), -2.0, 1e-12);
  opt.reanchor_frames = 0;
  EXPECT_THROW(VisionDrivenSolver(m, kRubber, m.node_sets.at("clamp"), tracked, opt), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::fem
