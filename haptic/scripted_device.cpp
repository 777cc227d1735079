#include "haptic/scripted_device.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

namespace beatsim::haptic {

DeviceLimits phantom_premium_15a_limits() {
  DeviceLimits l;
  const Eigen::Vector3d half(195.0 / 2, 270.0 / 2, 375.0 / 2);
  const Eigen::Vector3d centre(0, 0, 100);
  l.workspace = Eigen::AlignedBox3d(centre - half, centre + half);
  l.peak_force = 8.5;
  l.continuous_force = 1.4;
  l.max_stiffness = 3.5;
  l.position_resolution = 0.03;
  return l;
}

Trajectory load_trajectory_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot open trajectory file");
  auto samples = std::make_shared<std::vector<std::pair<double, Eigen::Vector3d>>>();
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string cell;
    double v[4];
    int n = 0;
    bool numeric = true;
    while (std::getline(s, cell, ',')) {
      if (n >= 4) {
        n = 5;
        break;
      }
      size_t used = 0;
      try {
        v[n] = std::stod(cell, &used);
      } catch (const std::exception&) {
        numeric = false;
      }
      if (numeric && cell.find_first_not_of(" \t\r", used) != std::string::npos) numeric = false;
      ++n;
    }
    if (!numeric && number == 1 && samples->empty()) continue;  // header
    if (!numeric || n != 4)
      throw std::invalid_argument(file.string() + ":" + std::to_string(number) +
                                  ": expected 4 numbers t_s,x_mm,y_mm,z_mm");
    for (double x : v)
      if (!std::isfinite(x))
        throw std::invalid_argument(file.string() + ":" + std::to_string(number) + ": non-finite value");
    if (!samples->empty() && !(v[0] > samples->back().first))
      throw std::invalid_argument(file.string() + ":" + std::to_string(number) +
                                  ": time must increase strictly");
    samples->emplace_back(v[0], Eigen::Vector3d(v[1], v[2], v[3]));
  }
  if (samples->empty()) throw std::invalid_argument(file.string() + ": no trajectory samples");
  return [samples](double t) -> Eigen::Vector3d {
    const auto& s = *samples;
    if (t <= s.front().first) return s.front().second;
    if (t >= s.back().first) return s.back().second;
    const auto it =
        std::upper_bound(s.begin(), s.end(), t, [](double a, const auto& b) { return a < b.first; });
    const auto& [t1, p1] = *it;
    const auto& [t0, p0] = *(it - 1);
    const double a = (t - t0) / (t1 - t0);
    return (1 - a) * p0 + a * p1;
  };
}

ScriptedDevice::ScriptedDevice(Trajectory trajectory, double period, DeviceLimits limits,
                               std::size_t record_capacity)
    : trajectory_(std::move(trajectory)), period_(period), limits_(limits), capacity_(record_capacity) {
  if (!trajectory_) throw std::invalid_argument("ScriptedDevice: empty trajectory");
  if (!(period > 0)) throw std::invalid_argument("ScriptedDevice: period must be > 0");
  forces_.reserve(capacity_);
}

void ScriptedDevice::open() { open_ = true; }
void ScriptedDevice::close() { open_ = false; }

void ScriptedDevice::read(DeviceState& state) {
  state.position = trajectory_(time_);
  state.time = time_;
}

void ScriptedDevice::write_force(const Eigen::Vector3d& force) {
  if (forces_.size() < capacity_)
    forces_.push_back({time_, force});
  else
    ++dropped_;
  time_ += period_;
}

}  // namespace beatsim::haptic
