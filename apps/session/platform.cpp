#include "apps/session/platform.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>

#include <chrono>
#include <fstream>

#include "haptic/servo_loop.hpp"  // monotonic_seconds, the session clock

namespace beatsim::session::platform {

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

bool pin_to(const std::vector<int>& cpus) {
  if (cpus.empty()) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

bool set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

bool set_timer_slack_1ns() { return prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0; }

[[gnu::noinline]] void prefault_stack() {
  volatile char buffer[128 * 1024];
  for (std::size_t i = 0; i < sizeof buffer; i += 4096) buffer[i] = 0;
}

bool lock_memory(bool want) {
#if defined(__SANITIZE_ADDRESS__)
  (void)want;
  return false;
#else
  return want && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
#endif
}

void unlock_memory() { munlockall(); }

void sleep_until(double epoch, double t) {
  const double now = haptic::monotonic_seconds() - epoch;
  if (t > now) std::this_thread::sleep_for(std::chrono::duration<double>(t - now));
}

double runqueue_ms_of_this_thread() {
  // ns on a CPU, ns waiting runnable on a run queue, time slices.
  std::ifstream in("/proc/thread-self/schedstat");
  unsigned long long run = 0, wait = 0;
  if (!(in >> run >> wait)) return -1;
  return static_cast<double>(wait) * 1e-6;
}

std::uint64_t involuntary_switches() {
  rusage u{};
  if (getrusage(RUSAGE_THREAD, &u) != 0) return 0;
  return static_cast<std::uint64_t>(u.ru_nivcsw);
}

bool cpu_jiffies(double& steal, double& total) {
  std::ifstream in("/proc/stat");
  std::string cpu;
  if (!(in >> cpu) || cpu != "cpu") return false;
  double v[8] = {};
  for (double& x : v)
    if (!(in >> x)) return false;
  steal = v[7];
  total = 0;
  for (double x : v) total += x;
  return true;
}

StallProbe::~StallProbe() { stop(); }

void StallProbe::start(int cpu, double epoch) {
  gaps_.reserve(1 << 17);
  ran_ = true;
  thread_ = std::thread([this, cpu, epoch] {
    pin_to({cpu});
    sched_param p{};
    pthread_setschedparam(pthread_self(), SCHED_IDLE, &p);  // runs only when the CPU is idle
    double prev = haptic::monotonic_seconds();
    while (!stop_.load(std::memory_order_relaxed)) {
      const double now = haptic::monotonic_seconds();
      if (now - prev > 0.5e-3) {
        if (gaps_.size() < gaps_.capacity())
          gaps_.emplace_back(prev - epoch, now - epoch);
        else
          ++dropped_;
      }
      prev = now;
    }
  });
}

void StallProbe::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace beatsim::session::platform
