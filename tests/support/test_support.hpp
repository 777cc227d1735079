// tests/support/test_support.hpp
// Where tests find third-party data and scratch space.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace beatsim::test {

// ../shared/data (CMake BEATSIM_DATA_DIR), or $BEATSIM_DATA when set.
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("BEATSIM_DATA")) return env;
  return BEATSIM_DATA_DIR;
}

// A fresh scratch directory `name` of the running test. It lives under a folder named after the
// test, because ctest -j runs tests in parallel processes and two tests asking for the same name
// must not clear each other's files.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const char* env = std::getenv("BEATSIM_TEST_TMP");
  std::filesystem::path dir = env ? env : "/tmp/beatsim-tests";
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
    dir /= std::string(info->test_suite_name()) + "." + info->name();
  dir /= name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::filesystem::path source_dir() { return BEATSIM_SOURCE_DIR; }

}  // namespace beatsim::test

// Skips the test, loudly, when a third-party data set is missing (CI always has it).
#define BEATSIM_REQUIRE_DATA(subdir)                                                           \
  do {                                                                                         \
    const auto beatsim_data_path_ = ::beatsim::test::data_dir() / (subdir);                    \
    if (!std::filesystem::exists(beatsim_data_path_)) {                                        \
      std::fprintf(stderr, "\n*** SKIPPED: third-party data %s is missing (see README) ***\n", \
                   beatsim_data_path_.c_str());                                                \
      GTEST_SKIP() << "third-party data missing: " << beatsim_data_path_;                      \
    }                                                                                          \
  } while (0)
