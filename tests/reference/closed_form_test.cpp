// The deck writer, CalculiX and the .dat reader together against a closed form: a thin clamped
// plate (a/t = 100, where Kirchhoff theory holds to about 0.1 %) whose centre is held by a bonded
// rigid disc pushed down. Skips loudly when ccx is not installed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "apps/reference/reference.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::reference {
namespace {

bool have_ccx() { return std::system("command -v ccx >/dev/null 2>&1") == 0; }

#define REQUIRE_CCX()                                                                               \
  do {                                                                                              \
    if (!have_ccx()) {                                                                              \
      std::fprintf(stderr, "\n*** SKIPPED: CalculiX (ccx, package calculix-ccx) is missing ***\n"); \
      GTEST_SKIP() << "ccx missing";                                                                \
    }                                                                                               \
  } while (0)

// Kirchhoff plate clamped at r = a with a rigid disc of radius b at its centre pushed by delta
// (w' = 0 at b), w positive along the load: w = C1 + C2 r^2 + C3 ln r + C4 r^2 ln r (Timoshenko &
// Woinowsky-Krieger, ch. 3, axisymmetric bending); the load through any circle is 8 pi D C4.
double rigid_disc_force(double a, double b, double t, double E, double nu, double delta) {
  const double D = E * t * t * t / (12 * (1 - nu * nu));
  auto w = [](double r) { return Eigen::RowVector4d(1, r * r, std::log(r), r * r * std::log(r)); };
  auto dw = [](double r) { return Eigen::RowVector4d(0, 2 * r, 1 / r, 2 * r * std::log(r) + r); };
  Eigen::Matrix4d A;
  A << w(a), dw(a), dw(b), w(b);
  const Eigen::Vector4d C = A.lu().solve(Eigen::Vector4d(0, 0, 0, delta));
  return 8 * std::numbers::pi * D * C(3);
}

TEST(ClosedForm, ThinPlateWithABondedRigidTipMatchesKirchhoff) {
  REQUIRE_CCX();
  ReferenceProblem p;
  p.membrane.thickness = 0.39;  // a / t = 100
  p.levels = {0, 0.01};         // small against t: linear
  p.mesh_level = 1;
  RunOptions o;
  o.cache_dir = test::scratch_dir("cache");
  const ReferenceResult r = solve(p, o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].force_N, 0);
  const double want = rigid_disc_force(39, p.tip_radius, 0.39, 27.2, 0.45, 0.01);
  std::printf("thin plate, rigid tip 0.01 mm: CalculiX %.6g N, Kirchhoff %.6g N (%+.2f %%)\n",
              r.rows[1].force_N, want, 100 * (r.rows[1].force_N / want - 1));
  EXPECT_NEAR(r.rows[1].force_N / want, 1.0, 0.01);
  EXPECT_NEAR(r.rows[1].tip_deflection_mm, 0.01, 1e-9);  // the prescribed depth, read back
  // The field read back: the depth under the tip, nothing at the clamped rim, decreasing between.
  EXPECT_NEAR(r.surface_displacement(1, {0, 0}).z(), -0.01, 1e-9);
  EXPECT_NEAR(r.surface_displacement(1, {39, 0}).z(), 0, 1e-12);
  EXPECT_LT(r.surface_displacement(1, {10, 0}).z(), r.surface_displacement(1, {20, 0}).z());
  // The same deck again comes from the cache, the identical numbers.
  const ReferenceResult again = solve(p, o);
  EXPECT_EQ(again.deck_hash, r.deck_hash);
  EXPECT_EQ(again.rows[1].force_N, r.rows[1].force_N);
}

// Centre deflection of a Kirchhoff clamped plate under a total load P spread uniformly over a
// central disc of radius c: the clamped-plate ring load's centre deflection
// P (a^2 - r^2 + 2 r^2 ln(r/a)) / (16 pi D) (Roark, Table 11.2) integrated over the disc.
double patch_centre_deflection(double a, double c, double t, double E, double nu, double P) {
  const double D = E * t * t * t / (12 * (1 - nu * nu));
  return P / (16 * std::numbers::pi * D) * (a * a - 0.75 * c * c + c * c * std::log(c / a));
}

TEST(ClosedForm, ThinPlateUnderAPressurePatchMatchesKirchhoff) {
  REQUIRE_CCX();
  ReferenceProblem p;
  p.membrane.thickness = 0.39;
  p.load = Load::pressure_patch;
  p.levels = {1e-4};  // N: a deflection far below t
  RunOptions o;
  o.cache_dir = test::scratch_dir("cache");
  const ReferenceResult r = solve(p, o);
  ASSERT_EQ(r.rows.size(), 1u);
  // The force read back is what the rim carries: the pressure times the footprint's area as
  // meshed (curved quadratic faces; within a fraction of a per cent of pi c^2).
  EXPECT_NEAR(r.rows[0].force_N / 1e-4, 1.0, 0.005);
  const double want = patch_centre_deflection(39, p.tip_radius, 0.39, 27.2, 0.45, r.rows[0].force_N);
  std::printf("thin plate, pressure patch: CalculiX %.6g mm, Kirchhoff %.6g mm (%+.2f %%)\n",
              r.rows[0].tip_deflection_mm, want, 100 * (r.rows[0].tip_deflection_mm / want - 1));
  // Level 1 is about 1 % too stiff (assets/reference/README.md, convergence), so 2 %.
  EXPECT_NEAR(r.rows[0].tip_deflection_mm / want, 1.0, 0.02);
}

}  // namespace
}  // namespace beatsim::reference
