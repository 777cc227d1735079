#include "haptic/input_device.hpp"

#include <stdexcept>

namespace beatsim::haptic {

InputDevice::InputDevice(double period, DeviceLimits limits, std::string name)
    : period_(period), limits_(limits), name_(std::move(name)) {
  if (!(period > 0 && period < 1)) throw std::invalid_argument("input device: period must lie in (0, 1) s");
  if (!limits_.workspace.isEmpty()) last_.position = limits_.workspace.center();
}

void InputDevice::set_pose(const Eigen::Vector3d& position, std::uint32_t buttons,
                           const Eigen::Quaterniond& orientation) {
  if (!position.allFinite() || !orientation.coeffs().allFinite()) return;
  DeviceState& s = pose_.back();
  s.position = limits_.workspace.isEmpty()
                   ? position
                   : position.cwiseMax(limits_.workspace.min()).cwiseMin(limits_.workspace.max());
  s.orientation = orientation;
  s.buttons = buttons;
  pose_.publish();
}

InputDevice::ForceReading InputDevice::commanded_force() {
  force_.take();
  return force_.current();
}

void InputDevice::open() {
  open_ = true;
  time_ = 0;
  count_ = 0;
}

void InputDevice::close() {
  if (open_) write_force(Eigen::Vector3d::Zero());
  open_ = false;
}

void InputDevice::read(DeviceState& state) {
  if (pose_.take()) {
    const DeviceState& p = pose_.current();
    last_.position = p.position;
    last_.orientation = p.orientation;
    last_.buttons = p.buttons;
  }
  last_.time = time_;
  state = last_;
}

void InputDevice::write_force(const Eigen::Vector3d& force) {
  ForceReading& r = force_.back();
  r.force = force.allFinite() ? force : Eigen::Vector3d::Zero();
  r.time = time_;
  r.count = ++count_;
  force_.publish();
  time_ += period_;
}

}  // namespace beatsim::haptic
