#include "apps/session/devices.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "haptic/simulated_phantom.hpp"

namespace beatsim::session {

DeviceChoice parse_device(std::string_view text, bool interactive_allowed) {
  if (text == "phantom-sim") return {DeviceKind::phantom_sim, {}};
  if (text.rfind("scripted:", 0) == 0) return {DeviceKind::scripted, std::string(text.substr(9))};
  if (interactive_allowed && text == "interactive") return {DeviceKind::interactive, {}};
  throw std::invalid_argument("--device '" + std::string(text) + "': expected " +
                              (interactive_allowed ? "interactive, " : "") + "phantom-sim or scripted:FILE");
}

haptic::Trajectory press_cycle(double x0, double y0, double z0) {
  return [x0, y0, z0](double t) {
    const double c = std::fmod(t, 4.0);
    double z = 8, x = x0;
    if (c < 1) {
      z = 8 - 12 * c;  // down to -4 mm
    } else if (c < 3) {
      z = -4;
      x = x0 + 5 * (1 - std::cos(std::numbers::pi * (c - 1)));  // out 10 mm along x and back
    } else {
      z = -4 + 12 * (c - 3);
    }
    return Eigen::Vector3d(x, y0, z0 + z);
  };
}

SessionDevice make_device(const DeviceChoice& choice, double rate, double duration, double press_z) {
  const double period = 1 / rate;
  SessionDevice out;
  switch (choice.kind) {
    case DeviceKind::phantom_sim:
      out.device = std::make_unique<haptic::SimulatedPhantom>(press_cycle(4, 3, press_z), period);
      break;
    case DeviceKind::scripted:
      out.device = std::make_unique<haptic::ScriptedDevice>(haptic::load_trajectory_csv(choice.file), period,
                                                            haptic::phantom_premium_15a_limits(),
                                                            static_cast<std::size_t>(duration * rate) + 16);
      break;
    case DeviceKind::interactive: {
      auto d =
          std::make_unique<haptic::InputDevice>(period, haptic::phantom_premium_15a_limits(), "interactive");
      out.input = d.get();
      out.device = std::move(d);
      break;
    }
  }
  return out;
}

}  // namespace beatsim::session
