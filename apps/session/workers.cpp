#include "apps/session/workers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <thread>

#include "apps/session/platform.hpp"
#include "apps/session/tick_log.hpp"

namespace beatsim::session {

using haptic::monotonic_seconds;

void SessionControl::fail(std::exception_ptr e) {
  {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (!error) error = e;
  }
  stop = true;
}

bool VisionWorker::dropped_out(double t) const {
  return t >= cfg_.dropout_start && t < cfg_.dropout_start + cfg_.dropout_length;
}

void VisionWorker::run() {
  const double epoch = control_.epoch;
  for (std::uint64_t k = 1; !control_.stop;) {
    const double t = static_cast<double>(k) / cfg_.camera_rate;
    platform::sleep_until(epoch, t);
    if (control_.stop) break;
    const double t0 = monotonic_seconds();
    TrackedFrame& f = frames_.back();
    source_.track(k, t, f);
    f.time = t;
    f.sequence = k;
    if (dropped_out(t)) f.valid = false;
    const bool valid = f.valid;
    frames_.publish();
    const double now = monotonic_seconds();
    const double ms = (now - t0) * 1e3;
    track_ms_sum += ms;
    track_ms_max = std::max(track_ms_max, ms);
    frames.fetch_add(1, std::memory_order_relaxed);
    if (!valid) invalid.fetch_add(1, std::memory_order_relaxed);
    // Tracking that ran past the next frame skips the frames it missed (camera frames are not
    // queued: the newest one counts).
    const auto next = std::max<std::uint64_t>(
        k + 1, static_cast<std::uint64_t>(std::floor((now - epoch) * cfg_.camera_rate)) + 1);
    skipped.fetch_add(next - k - 1, std::memory_order_relaxed);
    k = next;
  }
}

void ModelWorker::run() {
  const double epoch = control_.epoch;
  std::uint64_t seq = 2;  // 1 is the first model, made before the threads start
  for (std::uint64_t k = 1; !control_.stop;) {
    platform::sleep_until(epoch, (static_cast<double>(k) + 0.5) / cfg_.fem_rate);  // between frames
    if (control_.stop) break;
    const double now0 = monotonic_seconds();
    k = std::max<std::uint64_t>(k + 1, static_cast<std::uint64_t>((now0 - epoch) * cfg_.fem_rate) + 1);
    if (!frames_.take()) continue;  // no new frame: nothing to solve
    const TrackedFrame& f = frames_.current();
    feedback_.take();
    const double t0 = monotonic_seconds();
    haptic::ContactModel& back = models_.back();
    const bool ok = f.valid && stage_.update(f, feedback_.current(), seq, back);
    if (gate_.admit(ok, back)) {  // an invalid frame leaves the last good model in force
      publish(f, seq, t0);
      ++seq;
    }
    const double ms = (monotonic_seconds() - t0) * 1e3;
    solves.fetch_add(1, std::memory_order_relaxed);
    solve_ms_sum += ms;
    solve_ms_max = std::max(solve_ms_max, ms);
  }
}

void ModelWorker::publish(const TrackedFrame& f, std::uint64_t sequence, double t0) {
  ViewSurface& v = view_.back();
  v.positions = models_.back().surface.positions;
  v.tracked = f.points;
  v.tracked_valid = f.point_valid;
  v.sequence = sequence;
  v.refresh_ms = (monotonic_seconds() - t0) * 1e3;
  models_.publish();
  view_.publish();
  published.fetch_add(1, std::memory_order_relaxed);
}

void ServoWorker::run(int cpu, const std::vector<int>& workers) {
  if (cpu >= 0) {
    char text[160];
    int n = std::snprintf(text, sizeof text, "CPU %d (pinned; vision/FEM/logger on", cpu);
    for (int c : workers)
      if (n > 0 && n < 140) n += std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), " %d", c);
    if (n > 0 && n < 150) std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), ")");
    placement = platform::pin_to({cpu}) ? text : "not pinned (sched_setaffinity refused)";
  }
  timer_slack = platform::set_timer_slack_1ns();
  platform::prefault_stack();
  const double rq0 = platform::runqueue_ms_of_this_thread();
  const std::uint64_t iv0 = platform::involuntary_switches();
  try {
    loop_.run(duration_, &control_.stop);
  } catch (...) {
    control_.fail(std::current_exception());
  }
  const double rq1 = platform::runqueue_ms_of_this_thread();
  runqueue_ms = rq0 >= 0 && rq1 >= 0 ? rq1 - rq0 : -1;
  involuntary_switches = platform::involuntary_switches() - iv0;
  control_.loop_done.store(true, std::memory_order_release);
}

void LoggerWorker::take(const haptic::HapticSample& x) {
  contact_ticks += x.contact ? 1 : 0;
  if (!have_mode) {
    first_collision = x.collision;
    first_force = x.force_source;
    have_mode = true;
  } else if (x.collision != last_collision || x.force_source != last_force) {
    ++mode_switches;
  }
  last_collision = x.collision;
  last_force = x.force_source;
  if (log_) write_tick_log_row(*log_, x);
  const double started = x.time + x.lateness_us * 1e-6;
  if (std::abs(x.lateness_us) > 200) {
    ++status_.late;
    windows.push_back({x.time - spin_, started, false});
  }
  if (prev_start_ >= 0 && started - prev_start_ > 2e-3) {
    ++status_.missed;
    windows.push_back({prev_start_, started, true});
  }
  prev_start_ = started;
  ++status_.ticks;
  status_.last = x;
}

// Rates over the last ~0.5 s.
void LoggerWorker::measure_rates(double t) {
  if (t < next_rate_) return;
  const double dt = t - rate_t_;
  const std::uint64_t published = model_.published.load(std::memory_order_relaxed);
  status_.haptic_hz = static_cast<double>(status_.ticks - rate_ticks_) / dt;
  status_.vision_fps = static_cast<double>(status_.frames - rate_frames_) / dt;
  status_.fem_hz = static_cast<double>(published - rate_solves_) / dt;
  rate_t_ = t;
  rate_ticks_ = status_.ticks;
  rate_frames_ = status_.frames;
  rate_solves_ = published;
  next_rate_ = t + 0.5;
}

void LoggerWorker::run() {
  double next_report = 1;
  for (bool last = false; !last;) {
    last = control_.loop_done.load(std::memory_order_acquire);
    if (!last) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    loop_.log().drain([this](const haptic::HapticSample& x) { take(x); });
    const double t = monotonic_seconds() - control_.epoch;
    status_.frames = vision_.frames.load(std::memory_order_relaxed);
    status_.frames_invalid = vision_.invalid.load(std::memory_order_relaxed);
    status_.solves = model_.solves.load(std::memory_order_relaxed);
    measure_rates(t);
    status_slot_.publish(status_);
    if (progress_ && t >= next_report) {
      *progress_ << "session: " << static_cast<int>(t) << " s, " << status_.ticks << " ticks ("
                 << status_.late << " late), " << status_.frames << " frames, " << status_.solves
                 << " refreshes; vision " << status_.vision_fps << " fps, FEM " << status_.fem_hz
                 << " Hz, haptic " << status_.haptic_hz << " Hz\n";
      next_report += 1;
    }
  }
}

}  // namespace beatsim::session
