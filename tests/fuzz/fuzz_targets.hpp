// tests/fuzz/fuzz_targets.hpp
// The fuzz entry functions: one per parser a user can feed. Each takes arbitrary bytes, hands them
// to the parser the way a command would (a file on disk, an image decoded by OpenCV) and returns
// normally when the input was either accepted or rejected with std::invalid_argument (the
// project's bad-input error, exit 2 at the command line). Anything else is a finding: a crash or
// sanitizer report, another exception escaping (a command would exit 1, "failed"), or an accepted
// input that yields a non-finite value (Finding). libFuzzer drives them through fuzz_main.cpp;
// tests/fuzz/regression_test.cpp replays tests/fuzz/regressions/<target>/* through the same ones.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::fuzz {

using Entry = void (*)(const std::uint8_t* data, std::size_t size);

struct Target {
  const char* name;  // also the folder under tests/fuzz/regressions/
  Entry entry;
};

// An accepted input that produced something a valid input never may (a non-finite value, an
// inconsistent shape). Not derived from std::invalid_argument on purpose.
class Finding : public std::exception {
 public:
  explicit Finding(std::string what) : what_(std::move(what)) {}
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  std::string what_;
};

void scene_yaml(const std::uint8_t* data, std::size_t size);
void rig_yaml(const std::uint8_t* data, std::size_t size);
void tracks_csv(const std::uint8_t* data, std::size_t size);
void scripted_csv(const std::uint8_t* data, std::size_t size);
void session_csv(const std::uint8_t* data, std::size_t size);
void dot_image(const std::uint8_t* data, std::size_t size);
void ssd_image(const std::uint8_t* data, std::size_t size);

// Every target, in the order CI runs them.
const std::vector<Target>& targets();

}  // namespace beatsim::fuzz
