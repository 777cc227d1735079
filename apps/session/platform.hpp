// apps/session/platform.hpp
// Where the session's threads run and how the kernel schedules them, in one place (Linux):
// affinity, SCHED_FIFO and SCHED_IDLE, mlockall, timer slack, a prefaulted stack, the scheduler's
// own figures (run-queue wait, preemptions, hypervisor steal) and the idle spinner that tells a CPU
// stall from the loop's own lateness. Every call reports whether the kernel granted it; none
// throws.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace beatsim::session::platform {

// The CPUs this process may run on.
std::vector<int> allowed_cpus();
// Pins the calling thread to cpus; false when refused or cpus is empty.
bool pin_to(const std::vector<int>& cpus);
// SCHED_FIFO at priority for the calling thread; false when not permitted.
bool set_fifo(int priority);
// The kernel's default 50 us timer slack would delay every clock_nanosleep wake-up: 1 ns.
bool set_timer_slack_1ns();
// Touches the stack pages a real-time thread will use, so its first ticks take no page fault.
void prefault_stack();
// Page faults stall a real-time thread: locks the process in memory when permitted and asked.
// Not under AddressSanitizer: its shadow memory is terabytes of reserved address space.
bool lock_memory(bool want);
void unlock_memory();
// Sleeps until session time t (s) of a clock whose time 0 is epoch (s on CLOCK_MONOTONIC).
void sleep_until(double epoch, double t);

// The scheduler's figures for the calling thread: ms it waited runnable on a run queue
// (/proc/thread-self/schedstat; -1 when unreadable) and its involuntary context switches.
double runqueue_ms_of_this_thread();
std::uint64_t involuntary_switches();

// Steal and total jiffies of all CPUs (/proc/stat's first line); false when unreadable.
bool cpu_jiffies(double& steal, double& total);

// The idle spinner: a SCHED_IDLE thread on one CPU that records the windows [begin, end) (s,
// session clock) of over 0.5 ms in which that CPU did not run it: a late tick in such a window was
// the CPU's (hypervisor, kernel), not the loop's. It also keeps the virtual CPU from halting
// between ticks, using only CPU time nothing else wants.
class StallProbe {
 public:
  StallProbe() = default;
  ~StallProbe();
  StallProbe(const StallProbe&) = delete;
  StallProbe& operator=(const StallProbe&) = delete;
  // Starts the spinner on cpu; the gap list is reserved here, the spinner never allocates.
  void start(int cpu, double epoch);
  void stop();  // joins; idempotent
  bool ran() const { return ran_; }
  // Valid after stop().
  const std::vector<std::pair<double, double>>& gaps() const { return gaps_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::vector<std::pair<double, double>> gaps_;
  std::uint64_t dropped_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  bool ran_ = false;
};

}  // namespace beatsim::session::platform
