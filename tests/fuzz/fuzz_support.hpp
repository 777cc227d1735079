// tests/fuzz/fuzz_support.hpp
// Helpers of the fuzz entry functions: the input as a file (the parsers read paths) and checks.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "tests/fuzz/fuzz_targets.hpp"

namespace beatsim::fuzz {

// A scratch directory of this process (libFuzzer may run jobs in parallel processes).
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("beatsim-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes bytes to scratch()/name and returns the path.
inline std::filesystem::path write_input(std::string_view bytes, const std::string& name) {
  const auto path = scratch() / name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path.string() + ": cannot write the fuzz input");
  if (!bytes.empty()) std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  return path;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline void require(bool ok, const std::string& what) {
  if (!ok) throw Finding(what);
}

template <class Derived>
void require_finite(const Derived& m, const std::string& what) {
  require(m.allFinite(), what + " is not finite");
}

}  // namespace beatsim::fuzz
