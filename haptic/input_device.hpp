// haptic/input_device.hpp
// A device whose stylus is moved from another thread: the viewer's mouse/keyboard stylus
// (render/interactive_stylus.hpp) or any other input without force output. The writer thread
// sets the pose through a wait-free latest-value slot; the servo loop reads the newest pose each
// tick (no lock, no allocation) and its commanded force goes back through a second slot, so the
// viewer can draw the force the user would feel. Positions outside the workspace are clamped to
// it, as a real linkage stops at its limits; a non-finite pose is ignored (the last one is kept).
#pragma once

#include <cstdint>
#include <string>

#include "haptic/device.hpp"
#include "haptic/latest_value.hpp"

namespace beatsim::haptic {

class InputDevice final : public Device {
 public:
  // period: servo period, s (the device clock advances one period per write_force()).
  explicit InputDevice(double period, DeviceLimits limits = phantom_premium_15a_limits(),
                       std::string name = "input");

  // Writer side (one thread, e.g. the viewer's UI thread): the stylus tip (world, mm), buttons
  // (bit 0: primary) and orientation. Wait-free; call it whenever the input moves.
  void set_pose(const Eigen::Vector3d& position, std::uint32_t buttons = 0,
                const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity());

  struct ForceReading {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, last commanded by the servo loop
    double time = 0;                                  // s, device clock of that command
    std::uint64_t count = 0;                          // write_force() calls so far
  };
  // Reader side (one thread, e.g. the viewer): the newest commanded force. Wait-free.
  ForceReading commanded_force();

  void open() override;
  void close() override;
  void read(DeviceState& state) override;
  void write_force(const Eigen::Vector3d& force) override;
  const DeviceLimits& limits() const override { return limits_; }
  std::string name() const override { return name_; }

 private:
  double period_;
  DeviceLimits limits_;
  std::string name_;
  LatestValue<DeviceState> pose_;    // writer -> servo loop
  LatestValue<ForceReading> force_;  // servo loop -> viewer
  DeviceState last_;                 // servo side: the last good pose
  double time_ = 0;                  // servo side
  std::uint64_t count_ = 0;          // servo side
  bool open_ = false;
};

}  // namespace beatsim::haptic
