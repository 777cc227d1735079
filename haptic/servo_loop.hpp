// haptic/servo_loop.hpp
// The 1 kHz servo loop: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME to
// a little before the deadline, then a short spin), SCHED_FIFO when the process may use it (the
// statistics say whether it did). Each tick: take the newest contact model if one was published,
// read the device, run the pipeline, write the force, publish the contact feedback, push the
// tick's record into the ring. It takes no lock, allocates nothing and does no I/O; run() sets up
// everything before the first tick. A wake-up more than a period late skips the passed deadlines
// (counted in deadlines_skipped) instead of running them back to back.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "haptic/device.hpp"
#include "haptic/latest_value.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/spsc_ring.hpp"

namespace beatsim::haptic {

// Seconds on CLOCK_MONOTONIC: the session clock every thread stamps its values with.
double monotonic_seconds();

struct ServoConfig {
  double rate = 1000;                  // Hz
  double spin_time = 50e-6;            // s, spin before each deadline instead of sleeping
  bool realtime = true;                // try SCHED_FIFO
  int priority = 80;                   // SCHED_FIFO priority when realtime
  std::size_t log_capacity = 1 << 14;  // ticks held in the ring between drains
  double epoch = 0;                    // s on CLOCK_MONOTONIC that is session time 0 (0: at run())
};

struct TimingStats {
  std::uint64_t ticks_total = 0;
  std::uint64_t ticks_late = 0;    // started more than 0.2 ms off their deadline
  std::uint64_t ticks_missed = 0;  // period since the previous tick over 2 ms
  double compute_us_p50 = 0, compute_us_p99 = 0, compute_us_p999 = 0, compute_us_max = 0;
  double lateness_us_p999 = 0;  // of |start - deadline|
  double lateness_us_max = 0;
  double period_us_max = 0;
  std::uint64_t deadlines_skipped = 0;  // deadlines passed while descheduled, not run
  double within_fraction = 0;           // deadlines whose tick started within +-0.2 ms
  double force_max_N = 0;
  std::uint64_t model_refreshes = 0;
  std::uint64_t log_dropped = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t nonfinite = 0;
  std::string scheduling;  // "SCHED_FIFO 80" or why not
};

class ServoLoop {
 public:
  ServoLoop(Device& device, HapticPipeline& pipeline, LatestValue<ContactModel>& models, ServoConfig config,
            LatestValue<ContactFeedback>* feedback = nullptr);
  // Runs ticks until duration (s) has passed or *stop becomes true. Blocks the calling thread.
  void run(double duration, const std::atomic<bool>* stop = nullptr);
  TimingStats stats() const;
  SpscRing<HapticSample>& log() { return ring_; }
  std::uint64_t ticks() const { return ticks_.load(std::memory_order_relaxed); }

 private:
  Device& device_;
  HapticPipeline& pipeline_;
  LatestValue<ContactModel>& models_;
  LatestValue<ContactFeedback>* feedback_;
  ServoConfig config_;
  SpscRing<HapticSample> ring_;
  // Histograms: compute in 0.1 us bins up to 2 ms, |lateness| in 1 us bins up to 20 ms.
  std::vector<std::uint32_t> compute_hist_;
  std::vector<std::uint32_t> late_hist_;
  std::atomic<std::uint64_t> ticks_{0};
  std::uint64_t late_ = 0, missed_ = 0, refreshes_ = 0, skipped_ = 0;
  double compute_max_ = 0, late_max_ = 0, period_max_ = 0, force_max_ = 0;
  std::array<char, 96> scheduling_{"not run"};
};

}  // namespace beatsim::haptic
