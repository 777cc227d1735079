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

// A fresh scratch directory for one test, under the build tree.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const char* env = std::getenv("BEATSIM_TEST_TMP");
  std::filesystem::path dir = std::filesystem::path(env ? env : "/tmp/beatsim-tests") / name;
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
