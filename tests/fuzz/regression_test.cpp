// Replays every input under tests/fuzz/regressions/<target>/ (crashes the fuzzers found, kept
// after the fix) through the target's entry function: each must now be accepted or rejected with
// std::invalid_argument, without a crash, another exception or a Finding. Runs in every build
// with tests, the sanitizer one included, so a regression fails here before any fuzzing.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/fuzz/fuzz_targets.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::fuzz {

// gtest prints a parameter it cannot name as its bytes (pointers, different every run).
void PrintTo(const Target& t, std::ostream* os) { *os << t.name; }

namespace {

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class FuzzRegression : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzRegression, EveryKeptInputIsHandled) {
  const auto dir = test::source_dir() / "tests/fuzz/regressions" / GetParam().name;
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << ": no regression inputs for this target";
  int replayed = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    const std::string b = bytes_of(e.path());
    SCOPED_TRACE(e.path().string());
    try {
      GetParam().entry(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
    } catch (const std::exception& ex) {
      ADD_FAILURE() << e.path() << ": " << ex.what();
    }
    ++replayed;
  }
  ASSERT_GT(replayed, 0) << dir << " holds no input";
  std::printf("%s: %d regression inputs replayed\n", GetParam().name, replayed);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegression, ::testing::ValuesIn(targets()),
                         [](const auto& p) { return std::string(p.param.name); });

// Garbage every parser must refuse passes through each entry without a finding.
TEST(FuzzHarness, GarbageIsRejectedCleanly) {
  const std::string garbage = "frame,node\n1,2,3\n\x89PNG\r\n";
  for (const Target& t : targets())
    EXPECT_NO_THROW(t.entry(reinterpret_cast<const std::uint8_t*>(garbage.data()), garbage.size())) << t.name;
}

}  // namespace
}  // namespace beatsim::fuzz
