// Scripted-device CSV (haptic/scripted_device.hpp, `session --device scripted:FILE`), then the
// trajectory sampled where the device would (before, inside and after the samples).
#include <limits>

#include "haptic/scripted_device.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace beatsim::fuzz {

void scripted_csv(const std::uint8_t* data, std::size_t size) {
  const auto file = write_input(as_text(data, size), "trajectory.csv");
  haptic::Trajectory path;
  try {
    path = haptic::load_trajectory_csv(file);
  } catch (const std::invalid_argument&) {
    return;
  }
  for (double t : {-1e9, -1.0, 0.0, 1e-3, 0.5, 1.0, 2.5, 10.0, 1e9, std::numeric_limits<double>::max()})
    require_finite(path(t), "the trajectory at t = " + std::to_string(t));
}

}  // namespace beatsim::fuzz
