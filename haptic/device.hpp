// haptic/device.hpp
// One small device interface in the style of CHAI3D's cGenericHapticDevice: open, close, read the
// pose, write a force, and publish the limits the renderer must respect. The servo loop only does
// read -> compute -> write. A vendor backend (OpenHaptics, CHAI3D, libnifalcon) is one new file
// implementing Device. Units: mm, N, s; positions in the world frame (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>

namespace beatsim::haptic {

struct DeviceLimits {
  Eigen::AlignedBox3d workspace;   // reachable stylus positions, world frame, mm
  double peak_force = 0;           // N, short bursts
  double continuous_force = 0;     // N, sustained (thermal limit of the motors)
  double max_stiffness = 0;        // N/mm, largest virtual stiffness rendered stably at 1 kHz
  double position_resolution = 0;  // mm, nominal encoder resolution at the stylus tip
};

struct DeviceState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // stylus tip, world frame, mm
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::uint32_t buttons = 0;  // bit i set when button i is pressed
  double time = 0;            // s, the device's clock at the reading
};

class Device {
 public:
  virtual ~Device() = default;
  // Connects and calibrates; throws std::runtime_error when the device is not available.
  virtual void open() = 0;
  // Sends zero force and disconnects. Safe to call twice.
  virtual void close() = 0;
  // Latest pose. Called once per servo tick; must not block, allocate or do I/O.
  virtual void read(DeviceState& state) = 0;
  // Force on the stylus, world frame, N. Called once per servo tick after read(); simulated
  // devices advance their clock by one servo period here.
  virtual void write_force(const Eigen::Vector3d& force) = 0;
  virtual const DeviceLimits& limits() const = 0;
  virtual std::string name() const = 0;
};

// The limits of a SensAble PHANToM Premium 1.5A (vendor data sheet): 19.5 x 27 x 37.5 cm workspace,
// 8.5 N peak and 1.4 N continuous force, 3.5 N/mm stiffness, 0.03 mm nominal resolution. The
// workspace is centred on the world origin, 100 mm above the membrane plane.
DeviceLimits phantom_premium_15a_limits();

}  // namespace beatsim::haptic
