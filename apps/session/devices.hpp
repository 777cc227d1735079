// apps/session/devices.hpp
// The device a session runs with, chosen once from `--device`: a simulated PHANToM whose hand
// presses every 4 s, a scripted trajectory from a CSV file, or (the viewer) the interactive stylus.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "haptic/device.hpp"
#include "haptic/input_device.hpp"
#include "haptic/scripted_device.hpp"

namespace beatsim::session {

enum class DeviceKind { phantom_sim, scripted, interactive };

struct DeviceChoice {
  DeviceKind kind = DeviceKind::phantom_sim;
  std::string file;  // the CSV of scripted:FILE
};

// "phantom-sim", "scripted:FILE" or (interactive_allowed) "interactive". Throws
// std::invalid_argument naming --device and what it expects.
DeviceChoice parse_device(std::string_view text, bool interactive_allowed);

// The hand of the simulated PHANToM in a session: from 8 mm above (x0, y0, z0) (z0: the surface
// height there at rest), press 4 mm into the surface, slide 10 mm along x and back, release; every
// 4 s.
haptic::Trajectory press_cycle(double x0, double y0, double z0 = 0);

struct SessionDevice {
  std::unique_ptr<haptic::Device> device;
  haptic::InputDevice* input = nullptr;  // the device when interactive (the viewer writes its pose)
};

// rate: the haptic rate (Hz); duration (s) sizes a scripted device's force record; press_z: the
// surface height where the simulated hand presses (x = 4, y = 3 mm).
SessionDevice make_device(const DeviceChoice& choice, double rate, double duration, double press_z);

}  // namespace beatsim::session
