// A sweep under mpirun -np 2 writes byte for byte what the serial run writes (both splits); the
// speed-up of the two ranks is printed (not asserted: the machine is shared).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Ran {
  int code = -1;
  double seconds = 0;
  std::string out;
};

Ran run(const std::string& cmd, const fs::path& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system((cmd + " >'" + log.string() + "' 2>&1").c_str());
  Ran r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(log);
  return r;
}

void expect_same_tree(const fs::path& a, const fs::path& b) {
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const auto rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_EQ(slurp(e.path()), slurp(b / rel)) << rel << " differs";
    ++files;
  }
  std::size_t other = 0;
  for (const auto& e : fs::recursive_directory_iterator(b)) other += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, other);
  EXPECT_GT(files, 1u);
}

TEST(MpiSweep, TwoRanksWriteWhatTheSerialRunWrites) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "SKIPPED: mpirun is not installed";
  const fs::path dir = beatsim::test::scratch_dir("mpi");
  const fs::path yaml = dir / "sweep.yaml";
  std::ofstream(yaml) << "material.E: [5, 27.2]\ngeometry.thickness: [1.6, 2.4]\nmesh.n: [40]\n"
                         "fem.formulation: [linear, nonlinear]\n";
  const std::string demo = SWEEP_DEMO;
  const Ran serial =
      run("'" + demo + "' '" + yaml.string() + "' '" + (dir / "serial").string() + "'", dir / "serial.log");
  ASSERT_EQ(serial.code, 0) << serial.out;
  const std::string mpirun = "mpirun --allow-run-as-root --oversubscribe --bind-to none -np 2 ";
  const Ran rr = run(mpirun + "'" + demo + "' '" + yaml.string() + "' '" + (dir / "np2").string() + "'",
                     dir / "np2.log");
  ASSERT_EQ(rr.code, 0) << rr.out;
  EXPECT_NE(rr.out.find("on 2 rank(s)"), std::string::npos) << rr.out;
  const Ran blocks = run(
      mpirun + "'" + demo + "' '" + yaml.string() + "' '" + (dir / "blocks").string() + "' --split blocks",
      dir / "blocks.log");
  ASSERT_EQ(blocks.code, 0) << blocks.out;
  expect_same_tree(dir / "serial", dir / "np2");
  expect_same_tree(dir / "serial", dir / "blocks");
  // CPU seconds in the studies: the serial run's, and the busiest rank's (the critical path when
  // each rank has a core of its own, which a loaded machine does not give).
  auto cpu = [](const std::string& out) {
    double most = 0;
    const std::regex re(R"(cpu ([0-9.]+) s)");
    for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it)
      most = std::max(most, std::stod((*it)[1]));
    return most;
  };
  std::printf(
      "sweep at -np 2 (shared machine): wall clock with mpirun start-up: serial %.2f s, np 2 %.2f s, "
      "speed-up %.2f; CPU in the studies: serial %.3f s, busiest rank %.3f s, speed-up %.2f\n"
      "--- serial:\n%s--- np 2:\n%s",
      serial.seconds, rr.seconds, serial.seconds / rr.seconds, cpu(serial.out), cpu(rr.out),
      cpu(serial.out) / cpu(rr.out), serial.out.c_str(), rr.out.c_str());
}

TEST(MpiSweep, BadSweepFileExitsTwoNamingTheKey) {
  const fs::path dir = beatsim::test::scratch_dir("bad");
  std::ofstream(dir / "bad.yaml") << "material.E: []\n";
  const Ran r = run(std::string("'") + SWEEP_DEMO + "' '" + (dir / "bad.yaml").string() + "' '" +
                        (dir / "out").string() + "'",
                    dir / "log");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad.yaml: key 'material.E' has an empty list"), std::string::npos) << r.out;
}

}  // namespace
