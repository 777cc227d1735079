// beatsim reference on the command line: output files, bad input, CalculiX missing, failing or
// not converging (exit 2, the deck and CalculiX's last lines named, no cache entry), and a cache
// entry whose deck differs is never used.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "apps/reference/reference.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::reference {
namespace {
namespace fs = std::filesystem;

bool have_ccx() { return std::system("command -v ccx >/dev/null 2>&1") == 0; }

// A stand-in for ccx: a shell script with the given body.
fs::path fake_ccx(const fs::path& dir, const std::string& body) {
  const fs::path file = dir / "fake-ccx";
  std::ofstream(file) << "#!/bin/sh\n" << body << "\n";
  fs::permissions(file, fs::perms::owner_all);
  return file;
}

// Cache folder entries that look like complete results (a folder named by a hash with a .dat).
int complete_entries(const fs::path& cache) {
  int n = 0;
  if (!fs::exists(cache)) return 0;
  for (const auto& e : fs::directory_iterator(cache))
    if (e.is_directory() && e.path().filename().string().size() == 16 && fs::exists(e.path() / "deck.dat"))
      ++n;
  return n;
}

const std::string kQuick = " reference --level 1 --depth 0:1:2 --no-field ";

TEST(ReferenceCli, BadOptionsExitTwoWithAReason) {
  auto r = test::run_beatsim("reference --material neo-hookean -o /dev/null");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--nonlinear"), std::string::npos) << r.err;
  r = test::run_beatsim("reference --tip 38,0 -o /dev/null");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("inside the rim"), std::string::npos) << r.err;
  r = test::run_beatsim("reference --tip 15 -o /dev/null");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("X,Y"), std::string::npos) << r.err;
  r = test::run_beatsim("reference --material rubber --nonlinear -o /dev/null");
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_beatsim("reference --depth 5:1:0 -o /dev/null");
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_beatsim("reference --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Example"), std::string::npos);
}

TEST(ReferenceCli, MissingFailingOrStalledCalculixExitsTwoAndCachesNothing) {
  const fs::path dir = test::scratch_dir("ccx"), cache = dir / "cache";
  const std::string args = kQuick + "--cache '" + cache.string() + "' -o '" + (dir / "r.csv").string() + "'";
  ::setenv("BEATSIM_CCX", (dir / "no-such-ccx").c_str(), 1);
  auto r = test::run_beatsim(args);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("calculix-ccx"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deck.inp"), std::string::npos) << r.err;

  ::setenv("BEATSIM_CCX",
           fake_ccx(dir, "echo reading deck\necho '*ERROR in e_c3d: nonpositive jacobian'\nexit 1").c_str(),
           1);
  r = test::run_beatsim(args);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nonpositive jacobian"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deck.inp"), std::string::npos) << r.err;

  // Finishes without the output times: a run that did not converge.
  ::setenv("BEATSIM_CCX",
           fake_ccx(dir, "echo '*ERROR: too many cutbacks'\necho ' Job finished'\n: > deck.dat").c_str(), 1);
  r = test::run_beatsim(args);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("too many cutbacks"), std::string::npos) << r.err;
  ::unsetenv("BEATSIM_CCX");
  EXPECT_EQ(complete_entries(cache), 0);
  EXPECT_FALSE(fs::exists(dir / "r.csv"));
}

TEST(ReferenceCli, WritesTheTableAndTheFieldAndNeverUsesAForeignCacheEntry) {
  if (!have_ccx()) {
    std::fprintf(stderr, "\n*** SKIPPED: CalculiX (ccx, package calculix-ccx) is missing ***\n");
    GTEST_SKIP() << "ccx missing";
  }
  const fs::path dir = test::scratch_dir("run"), cache = dir / "cache";
  const std::string args = " reference --level 1 --depth 0:1:2 --tip 15,10 --cache '" + cache.string() +
                           "' -o '" + (dir / "r.csv").string() + "'";
  auto r = test::run_beatsim(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReferenceResult first = read_csv(dir / "r.csv");
  ASSERT_EQ(first.rows.size(), 3u);
  EXPECT_GT(first.rows[1].force_N, 0);
  EXPECT_NEAR(first.rows[2].force_N, 2 * first.rows[1].force_N, 1e-9 * first.rows[2].force_N);
  EXPECT_NE(test::slurp(dir / "r.csv").find("depth_mm,force_N,tip_deflection_mm\n"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "r.pvd"));
  EXPECT_TRUE(fs::exists(dir / "r_vtu" / "depth_02.vtu"));
  ASSERT_EQ(complete_entries(cache), 1);
  // Plant a foreign deck and a forged result under the same hash: it must be solved again.
  const fs::path entry = cache / first.deck_hash;
  std::ofstream(entry / "deck.inp", std::ios::app) << "** another deck\n";
  std::string dat = test::slurp(entry / "deck.dat");
  for (auto at = dat.find("E+"); at != std::string::npos; at = dat.find("E+", at + 2)) dat[at - 1] = '9';
  std::ofstream(entry / "deck.dat") << dat;
  r = test::run_beatsim(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("solving deck"), std::string::npos) << r.err;
  const ReferenceResult second = read_csv(dir / "r.csv");
  EXPECT_EQ(second.rows[2].force_N, first.rows[2].force_N);
}

}  // namespace
}  // namespace beatsim::reference
