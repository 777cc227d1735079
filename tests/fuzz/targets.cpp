#include "tests/fuzz/fuzz_targets.hpp"

namespace beatsim::fuzz {

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"scene_yaml", scene_yaml},     {"rig_yaml", rig_yaml},       {"tracks_csv", tracks_csv},
      {"scripted_csv", scripted_csv}, {"session_csv", session_csv}, {"dot_image", dot_image},
      {"ssd_image", ssd_image},
  };
  return all;
}

}  // namespace beatsim::fuzz
