#include "haptic/safety.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "haptic/contact_model.hpp"

namespace beatsim::haptic {

SafetyFilter::SafetyFilter(const DeviceLimits& limits, SafetyConfig config, double period)
    : limits_(limits), config_(config), period_(period) {
  if (!(period > 0)) throw std::invalid_argument("safety: period must be > 0");
  if (!(config.ramp_in_time >= 0 && config.watchdog_timeout > 0 && config.watchdog_ramp_time >= 0 &&
        config.rate_limit > 0 && config.thermal_time > 0))
    throw std::invalid_argument("safety: times and rate limit must be positive");
  if (!(limits.peak_force > 0)) throw std::invalid_argument("safety: device peak force must be > 0");
}

Eigen::Vector3d SafetyFilter::apply(const Eigen::Vector3d& requested, double model_age) {
  Eigen::Vector3d f = requested;
  if (!f.allFinite()) {
    ++status_.nonfinite;
    f.setZero();
  }
  // Watchdog and ramps: the gain moves towards its target at a fixed rate.
  const bool stale = !(model_age <= config_.watchdog_timeout);  // NaN age counts as stale
  if (stale && !status_.watchdog) ++status_.trips;
  status_.watchdog = stale;
  if (stale) {
    const double step = config_.watchdog_ramp_time > 0 ? period_ / config_.watchdog_ramp_time : 1.0;
    status_.gain = std::max(0.0, status_.gain - step);
  } else {
    const double step = config_.ramp_in_time > 0 ? period_ / config_.ramp_in_time : 1.0;
    status_.gain = std::min(1.0, status_.gain + step);
  }
  f *= status_.gain;
  // Magnitude: peak, or continuous when the thermal budget is spent.
  status_.clamped = false;
  const double cont = limits_.continuous_force > 0 ? limits_.continuous_force : limits_.peak_force;
  const double limit = mean_square_ > cont * cont ? cont : limits_.peak_force;
  const double norm = f.norm();
  if (norm > limit) {
    f *= limit / norm;
    status_.clamped = true;
  }
  // Rate limit on the change of the force vector.
  const double max_step = config_.rate_limit * period_;
  const Eigen::Vector3d change = f - last_;
  if (change.norm() > max_step) {
    f = last_ + change * (max_step / change.norm());
    status_.clamped = true;
  }
  if (!f.allFinite()) f.setZero();  // cannot happen; the device never sees a NaN regardless
  const double a = period_ / config_.thermal_time;
  mean_square_ += a * (f.squaredNorm() - mean_square_);
  last_ = f;
  return f;
}

bool ModelGate::admit(bool frame_valid, ContactModel& model) {
  if (!frame_valid || !prepare_contact_model(model)) {
    ++rejected_;
    return false;
  }
  return true;
}

}  // namespace beatsim::haptic
