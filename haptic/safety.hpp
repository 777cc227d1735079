// haptic/safety.hpp
// The last stage before the device, once per tick: a non-finite request becomes zero; a gain
// ramps the force in at start; a watchdog ramps it to zero when the model is older than the
// timeout (vision or FEM stopped) and ramps it back in when updates resume; the magnitude is
// clamped to the peak force, and to the continuous force when the mean square force over the
// thermal window exceeds it; the change per tick is rate limited. The output is always finite.
// ModelGate is the producer-side half: a tracked frame flagged invalid, or a model that fails
// prepare_contact_model, is not published, so the last good model stays in force.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "haptic/device.hpp"

namespace beatsim::haptic {

struct SafetyConfig {
  double ramp_in_time = 0.5;         // s, 0 -> full force at start and after a watchdog trip
  double watchdog_timeout = 0.2;     // s, model age that trips the watchdog
  double watchdog_ramp_time = 0.04;  // s, full -> zero force after a trip (within the 50 ms asked)
  double rate_limit = 500;           // N/s, largest change of the force vector
  double thermal_time = 2.0;         // s, time constant of the mean square force
};

struct SafetyStatus {
  double gain = 0;              // current ramp gain in [0, 1]
  bool watchdog = false;        // tripped now
  bool clamped = false;         // magnitude or rate limited this tick
  std::uint64_t nonfinite = 0;  // non-finite requests replaced so far
  std::uint64_t trips = 0;      // watchdog trips so far
};

class SafetyFilter {
 public:
  SafetyFilter(const DeviceLimits& limits, SafetyConfig config, double period);
  // requested: the renderer's force (N); model_age: s since the model's tracked frame (infinite
  // when there is no model). Returns the force to send.
  Eigen::Vector3d apply(const Eigen::Vector3d& requested, double model_age);
  const SafetyStatus& status() const { return status_; }
  const SafetyConfig& config() const { return config_; }

 private:
  DeviceLimits limits_;
  SafetyConfig config_;
  double period_;
  double mean_square_ = 0;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  SafetyStatus status_;
};

struct ContactModel;
class ModelGate {
 public:
  // frame_valid: the tracked frame's flag. Calls prepare_contact_model; true when model may be
  // published.
  bool admit(bool frame_valid, ContactModel& model);
  std::uint64_t rejected() const { return rejected_; }

 private:
  std::uint64_t rejected_ = 0;
};

}  // namespace beatsim::haptic
