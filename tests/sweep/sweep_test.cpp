// The sweep library: parsing (bad files named with their key), the cartesian product's order, the
// split over ranks, and a serial run of the same jobs.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "apps/sweep/sweep.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::sweep {
namespace {

const std::vector<std::string> kKeys = {"material.E", "geometry.thickness", "fem.formulation", "reference"};

std::string error_of(const std::string& yaml) {
  try {
    parse_sweep(yaml, "study.yaml", kKeys);
  } catch (const SweepError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SweepFile, ParsesListsInFileOrder) {
  const Sweep s =
      parse_sweep("material.E: [5, 27.20]\nfem.formulation: [linear, nonlinear]\nreference: [calculix]\n",
                  "study.yaml", kKeys);
  ASSERT_EQ(s.axes.size(), 3u);
  EXPECT_EQ(s.axes[0].key, "material.E");
  EXPECT_EQ(s.axes[0].values, (std::vector<std::string>{"5", "27.20"})) << "values stay as written";
  EXPECT_EQ(s.axes[2].values, (std::vector<std::string>{"calculix"}));
}

TEST(SweepFile, BadFilesNameTheFileAndTheKey) {
  const std::string unknown = error_of("material.E: [5]\nmaterial.X: [1, 2]\n");
  EXPECT_NE(unknown.find("study.yaml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("'material.X'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("geometry.thickness"), std::string::npos) << "lists the valid keys: " << unknown;
  const std::string empty = error_of("geometry.thickness: []\n");
  EXPECT_NE(empty.find("'geometry.thickness' has an empty list"), std::string::npos) << empty;
  const std::string scalar = error_of("reference: calculix\n");
  EXPECT_NE(scalar.find("'reference' must have a list"), std::string::npos) << scalar;
  EXPECT_NE(error_of("- material.E\n- 5\n").find("study.yaml: a sweep file is a map"), std::string::npos);
  EXPECT_NE(error_of("").find("is a map"), std::string::npos);
  EXPECT_NE(error_of("material.E: [[1, 2]]\n").find("plain scalar"), std::string::npos);
  EXPECT_NE(error_of("material.E: [1\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of("material.E: [1]\nmaterial.E: [2]\n").find("twice"), std::string::npos);
  try {
    load_sweep("/nonexistent/sweep.yaml", kKeys);
    FAIL();
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sweep.yaml: cannot read"), std::string::npos);
  }
}

TEST(SweepExpand, CartesianProductLastKeyFastest) {
  const Sweep s = parse_sweep("material.E: [5, 27.2]\ngeometry.thickness: [1.6, 2.4, 3.2]\n", "s", kKeys);
  const auto c = expand(s);
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(describe(c[0]), "material.E=5 geometry.thickness=1.6");
  EXPECT_EQ(describe(c[1]), "material.E=5 geometry.thickness=2.4");
  EXPECT_EQ(describe(c[3]), "material.E=27.2 geometry.thickness=1.6");
  EXPECT_EQ(describe(c[5]), "material.E=27.2 geometry.thickness=3.2");
  std::set<std::string> distinct;
  for (const auto& x : c) distinct.insert(describe(x));
  EXPECT_EQ(distinct.size(), 6u);
  EXPECT_EQ(value_of(c[4], "geometry.thickness"), "2.4");
  EXPECT_EQ(value_of(c[4], "reference", "none"), "none");
}

TEST(SweepSplit, EveryConfigurationOnExactlyOneRank) {
  for (Split split : {Split::round_robin, Split::blocks})
    for (std::size_t n : {0u, 1u, 5u, 12u, 13u})
      for (int size : {1, 2, 3, 5}) {
        std::vector<int> count(n, 0);
        std::size_t biggest = 0, smallest = n + 1;
        for (int r = 0; r < size; ++r) {
          const auto mine = assignment(n, r, size, split);
          biggest = std::max(biggest, mine.size());
          smallest = std::min(smallest, mine.size());
          for (std::size_t i : mine) ++count.at(i);
        }
        for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(count[i], 1) << "n " << n << " size " << size;
        EXPECT_LE(biggest - smallest, 1u) << "balanced to one configuration";
      }
}

TEST(SweepRun, SerialRunKeepsConfigurationOrderAndNamesAFailure) {
  Context ctx;  // not started by mpirun: one serial rank
  EXPECT_EQ(ctx.size(), 1);
  EXPECT_FALSE(ctx.distributed());
  const auto configs = expand(parse_sweep("material.E: [1, 2, 3]\nreference: [a, b]\n", "s", kKeys));
  const auto out = run(ctx, configs, [](std::size_t i, const Configuration& c) {
    return Output{std::to_string(i) + ":" + describe(c), {{"f" + std::to_string(i), std::string(i, 'x')}}};
  });
  ASSERT_EQ(out.size(), 6u);
  for (std::size_t i = 0; i < out.size(); ++i)
    EXPECT_EQ(out[i].row, std::to_string(i) + ":" + describe(configs[i]));
  const auto dir = test::scratch_dir("files");
  write_files(dir, out);
  EXPECT_EQ(std::filesystem::file_size(dir / "f5"), 5u);
  EXPECT_THROW(write_files(dir, {{"", {{"../escape", "x"}}}}), SweepError);
  EXPECT_THROW(write_files(dir, {{"", {{"a", "x"}}}, {"", {{"a", "y"}}}}), SweepError);
  try {
    run(ctx, configs, [](std::size_t i, const Configuration&) -> Output {
      if (i == 4) throw std::runtime_error("solver diverged");
      return {};
    });
    FAIL();
  } catch (const SweepError& e) {
    EXPECT_NE(
        std::string(e.what()).find("configuration 5 (material.E=3 reference=a) failed: solver diverged"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace beatsim::sweep
