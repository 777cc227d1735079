#include "haptic/servo_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace beatsim::haptic {
namespace {

constexpr double kCompBin = 0.1;  // us
constexpr std::size_t kCompBins = 20000;
constexpr double kLateBin = 1.0;  // us
constexpr std::size_t kLateBins = 20000;

timespec to_timespec(double s) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(s));
  ts.tv_nsec = static_cast<long>((s - std::floor(s)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

double percentile(const std::vector<std::uint32_t>& hist, double bin, double q, std::uint64_t total) {
  if (total == 0) return 0;
  const double target = q * static_cast<double>(total);
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < hist.size(); ++i) {
    sum += hist[i];
    if (static_cast<double>(sum) >= target) return (static_cast<double>(i) + 1) * bin;
  }
  return static_cast<double>(hist.size()) * bin;
}

}  // namespace

double monotonic_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

ServoLoop::ServoLoop(Device& device, HapticPipeline& pipeline, LatestValue<ContactModel>& models,
                     ServoConfig config, LatestValue<ContactFeedback>* feedback)
    : device_(device),
      pipeline_(pipeline),
      models_(models),
      feedback_(feedback),
      config_(config),
      ring_(config.log_capacity),
      compute_hist_(kCompBins, 0),
      late_hist_(kLateBins, 0) {
  if (!(config.rate >= 100 && config.rate <= 10000))
    throw std::invalid_argument("servo: rate " + std::to_string(config.rate) + " Hz outside [100, 10000]");
  if (!(config.spin_time >= 0 && config.spin_time < 1 / config.rate))
    throw std::invalid_argument("servo: spin_time must lie in [0, period)");
}

void ServoLoop::run(double duration, const std::atomic<bool>* stop) {
  // A fixed buffer, not a string: run() allocates nothing.
  std::snprintf(scheduling_.data(), scheduling_.size(), "SCHED_OTHER (real-time not requested)");
  if (config_.realtime) {
    sched_param param{};
    param.sched_priority = config_.priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err == 0)
      std::snprintf(scheduling_.data(), scheduling_.size(), "SCHED_FIFO %d", config_.priority);
    else
      std::snprintf(scheduling_.data(), scheduling_.size(),
                    "SCHED_OTHER (SCHED_FIFO not permitted: errno %d)", err);
  }
  const double period = 1 / config_.rate;
  const double epoch = config_.epoch > 0 ? config_.epoch : monotonic_seconds();
  const double start = monotonic_seconds() - epoch;
  const std::uint64_t n_ticks = static_cast<std::uint64_t>(std::llround(duration * config_.rate));
  DeviceState state;
  double previous_start = -1;
  for (std::uint64_t i = 0; i < n_ticks; ++i) {
    if (stop && stop->load(std::memory_order_relaxed)) break;
    const double deadline = start + static_cast<double>(i + 1) * period;
    // Sleep to just before the deadline, then spin (the scheduler wakes us late by tens of us).
    const double wake = deadline - config_.spin_time;
    if (monotonic_seconds() - epoch < wake) {
      const timespec ts = to_timespec(epoch + wake);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
    }
    double now = monotonic_seconds() - epoch;
    if (now - deadline > period) {
      // Overrun (the thread was descheduled): running the passed deadlines back to back would only
      // send stale forces late. Skip to the next future deadline and count what was skipped.
      const auto k = static_cast<std::uint64_t>((now - deadline) / period);
      skipped_ += k;
      i += k - 1;  // the loop's ++i moves to the first future deadline
      continue;
    }
    while (now < deadline) now = monotonic_seconds() - epoch;
    const double t0 = now;

    if (models_.has_new()) {
      pipeline_.capture(models_.current().valid ? &models_.current() : nullptr);
      models_.take();
      pipeline_.refresh(models_.current(), deadline);
      ++refreshes_;
    }
    device_.read(state);
    const ContactModel* model = models_.current().valid ? &models_.current() : nullptr;
    HapticSample s = pipeline_.step(deadline, state.position, model);
    device_.write_force(s.force);
    if (feedback_) feedback_->publish(pipeline_.feedback());
    const double t1 = monotonic_seconds() - epoch;

    s.lateness_us = (t0 - deadline) * 1e6;
    s.compute_us = (t1 - t0) * 1e6;
    const double late_abs = std::abs(s.lateness_us);
    if (late_abs > 200) ++late_;
    if (previous_start >= 0 && t0 - previous_start > 2e-3) ++missed_;
    if (previous_start >= 0) period_max_ = std::max(period_max_, (t0 - previous_start) * 1e6);
    previous_start = t0;
    ++compute_hist_[std::min(kCompBins - 1, static_cast<std::size_t>(s.compute_us / kCompBin))];
    ++late_hist_[std::min(kLateBins - 1, static_cast<std::size_t>(late_abs / kLateBin))];
    compute_max_ = std::max(compute_max_, s.compute_us);
    late_max_ = std::max(late_max_, late_abs);
    force_max_ = std::max(force_max_, s.force.norm());
    ring_.push(s);
    ticks_.fetch_add(1, std::memory_order_relaxed);
  }
  device_.write_force(Eigen::Vector3d::Zero());
}

TimingStats ServoLoop::stats() const {
  TimingStats st;
  st.ticks_total = ticks_.load();
  st.ticks_late = late_;
  st.ticks_missed = missed_;
  st.compute_us_p50 = percentile(compute_hist_, kCompBin, 0.5, st.ticks_total);
  st.compute_us_p99 = percentile(compute_hist_, kCompBin, 0.99, st.ticks_total);
  st.compute_us_p999 = percentile(compute_hist_, kCompBin, 0.999, st.ticks_total);
  st.compute_us_max = compute_max_;
  st.lateness_us_p999 = percentile(late_hist_, kLateBin, 0.999, st.ticks_total);
  st.lateness_us_max = late_max_;
  st.period_us_max = period_max_;
  st.deadlines_skipped = skipped_;
  // Over deadlines, not ticks: a skipped deadline is not on time.
  const double deadlines = static_cast<double>(st.ticks_total + skipped_);
  st.within_fraction =
      deadlines > 0 ? (static_cast<double>(st.ticks_total) - static_cast<double>(late_)) / deadlines : 0.0;
  st.force_max_N = force_max_;
  st.model_refreshes = refreshes_;
  st.log_dropped = ring_.dropped();
  st.watchdog_trips = pipeline_.safety().status().trips;
  st.nonfinite = pipeline_.safety().status().nonfinite;
  st.scheduling = scheduling_.data();
  return st;
}

}  // namespace beatsim::haptic
