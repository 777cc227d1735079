// The libFuzzer entry of one target: BEATSIM_FUZZ_ENTRY names its function (tests/fuzz/CMakeLists.txt).
#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  beatsim::fuzz::BEATSIM_FUZZ_ENTRY(data, size);
  return 0;
}
