// haptic/scripted_device.hpp
// A device whose stylus follows a prescribed trajectory (a function of time, or a CSV file
// t_s,x_mm,y_mm,z_mm) and ignores the forces it is sent, recording every one of them. For tests
// and for replaying a recorded motion through the whole pipeline. Its clock advances one servo
// period per write_force(), so a run is repeatable tick for tick.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "haptic/device.hpp"

namespace beatsim::haptic {

using Trajectory = std::function<Eigen::Vector3d(double t)>;

// Piecewise-linear trajectory through (t, position) samples, held constant outside them.
// CSV: an optional header line, then rows "t,x,y,z" (s, mm) with strictly increasing t.
// Throws std::invalid_argument naming the file, the line and the problem.
Trajectory load_trajectory_csv(const std::filesystem::path& file);

class ScriptedDevice final : public Device {
 public:
  // period: servo period, s. record_capacity: forces kept (reserved up front; older ones are not
  // overwritten, further ones are counted in dropped_records()).
  ScriptedDevice(Trajectory trajectory, double period, DeviceLimits limits = phantom_premium_15a_limits(),
                 std::size_t record_capacity = 1 << 20);

  void open() override;
  void close() override;
  void read(DeviceState& state) override;
  void write_force(const Eigen::Vector3d& force) override;
  const DeviceLimits& limits() const override { return limits_; }
  std::string name() const override { return "scripted"; }

  struct Record {
    double time;
    Eigen::Vector3d force;
  };
  const std::vector<Record>& forces() const { return forces_; }
  std::size_t dropped_records() const { return dropped_; }

 private:
  Trajectory trajectory_;
  double period_;
  DeviceLimits limits_;
  std::vector<Record> forces_;
  std::size_t capacity_;
  std::size_t dropped_ = 0;
  double time_ = 0;
  bool open_ = false;
};

}  // namespace beatsim::haptic
