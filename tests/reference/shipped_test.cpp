// The shipped results in assets/reference: their decks are what the writer makes today, one
// linear deck solved again unchanged gives the shipped numbers, and the lookup finds them.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "apps/reference/reference.hpp"
#include "mesh/scene.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::reference {
namespace {

// The problem the shipped file was made from (beatsim reference --ship assets/reference) at the
// mesh level its header records.
ReferenceProblem shipped_problem(double x, double y, bool nonlinear, int level) {
  ReferenceProblem p = membrane_problem(mesh::load_scene("membrane"));
  p.mesh_level = level;
  p.load_point = {x, y};
  for (int k = 0; k <= 10; ++k) p.levels.push_back(0.5 * k);
  p.nonlinear = nonlinear;
  return p;
}

std::filesystem::path asset(const std::string& name) { return shipped_dir() / name; }

TEST(Shipped, EveryFileMatchesTheDeckTheWriterMakesToday) {
  for (const auto& [file, x, y, nl] : {std::tuple{"membrane_centre_linear.csv", 0.0, 0.0, false},
                                       std::tuple{"membrane_centre_nlgeom.csv", 0.0, 0.0, true},
                                       std::tuple{"membrane_15_10_linear.csv", 15.0, 10.0, false},
                                       std::tuple{"membrane_15_10_nlgeom.csv", 15.0, 10.0, true},
                                       std::tuple{"membrane_centre_linear_level4.csv", 0.0, 0.0, false},
                                       std::tuple{"membrane_15_10_linear_level4.csv", 15.0, 10.0, false}}) {
    ASSERT_TRUE(std::filesystem::exists(asset(file))) << asset(file);
    const ReferenceResult r = read_csv(asset(file));
    const ReferenceProblem p = shipped_problem(x, y, nl, r.problem.mesh_level);
    EXPECT_EQ(r.deck_hash, deck_hash(deck_text(p)))
        << file << ": stale; run beatsim reference --ship assets/reference";
    const auto found = shipped(p);
    ASSERT_TRUE(found.has_value()) << file;
    ASSERT_EQ(found->rows.size(), 11u);
    // The lookup returns the finest level shipped for the problem.
    EXPECT_EQ(found->problem.mesh_level, nl ? r.problem.mesh_level : 4) << file;
    if (found->problem.mesh_level == r.problem.mesh_level) {
      EXPECT_EQ(found->rows[10].force_N, r.rows[10].force_N);
    }
  }
  ReferenceProblem other =
      shipped_problem(0, 0, false, read_csv(asset("membrane_centre_linear.csv")).problem.mesh_level);
  other.membrane.E = 20;
  EXPECT_FALSE(shipped(other).has_value()) << "a result whose deck hash differs is never used";
}

TEST(Shipped, NonlinearStiffensAndOffCentreIsStiffer) {
  const ReferenceResult lc = read_csv(asset("membrane_centre_linear.csv"));
  const ReferenceResult nc = read_csv(asset("membrane_centre_nlgeom.csv"));
  const ReferenceResult lo = read_csv(asset("membrane_15_10_linear.csv"));
  double last_ratio = 1;
  for (std::size_t k = 1; k < lc.rows.size(); ++k) {
    const double ratio = nc.rows[k].force_N / lc.rows[k].force_N;
    EXPECT_GT(ratio, last_ratio) << "membrane stretching adds stiffness with depth, row " << k;
    last_ratio = ratio;
    EXPECT_GT(lo.rows[k].force_N, lc.rows[k].force_N) << "nearer the clamp is stiffer";
  }
}

TEST(Shipped, DotDisplacementsMatchTheirDeckAndThePushedTip) {
  const auto scene = mesh::load_scene("membrane");
  for (bool nl : {false, true}) {
    const ReferenceProblem p =
        shipped_problem(0, 0, nl, read_csv(asset("membrane_centre_linear.csv")).problem.mesh_level);
    const auto dots = shipped_points(p);
    ASSERT_TRUE(dots.has_value()) << "no shipped *_dots.csv for the centre, nonlinear " << nl;
    ASSERT_EQ(dots->points.size(), scene.membrane.dots.size());
    ASSERT_EQ(dots->levels.size(), 11u);
    for (std::size_t k = 0; k < dots->points.size(); ++k) {
      const auto& u = dots->displacement[10];
      EXPECT_LE(u(static_cast<Eigen::Index>(k), 2), 1e-9) << "the membrane only sinks, dot " << k;
      EXPECT_GE(u(static_cast<Eigen::Index>(k), 2), -5 - 1e-9) << "nothing sinks below the tip, dot " << k;
      if (dots->points[k].norm() < 1e-9) {
        EXPECT_NEAR(u(static_cast<Eigen::Index>(k), 2), -5, 1e-6) << "the dot under the tip follows it";
      }
    }
  }
}

TEST(Shipped, ALinearDeckSolvedAgainUnchangedGivesTheShippedNumbers) {
  if (std::system("command -v ccx >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "\n*** SKIPPED: CalculiX (ccx, package calculix-ccx) is missing ***\n");
    GTEST_SKIP() << "ccx missing";
  }
  const ReferenceResult want = read_csv(asset("membrane_15_10_linear.csv"));
  RunOptions o;
  o.cache_dir = test::scratch_dir("cache");  // empty: CalculiX really runs
  const ReferenceResult got = solve(shipped_problem(15, 10, false, want.problem.mesh_level), o);
  ASSERT_EQ(got.deck_hash, want.deck_hash);
  ASSERT_EQ(got.rows.size(), want.rows.size());
  for (std::size_t k = 0; k < got.rows.size(); ++k) {
    EXPECT_NEAR(got.rows[k].force_N, want.rows[k].force_N, 1e-7 * std::abs(want.rows[k].force_N) + 1e-12)
        << k;
    EXPECT_NEAR(got.rows[k].tip_deflection_mm, want.rows[k].tip_deflection_mm, 1e-9) << k;
  }
}

}  // namespace
}  // namespace beatsim::reference
