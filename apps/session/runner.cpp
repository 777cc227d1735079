#include "apps/session/runner.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <ostream>
#include <stdexcept>

#include "haptic/latest_value.hpp"
#include "haptic/safety.hpp"

namespace beatsim::session {

using haptic::CollisionMode;
using haptic::ContactFeedback;
using haptic::ContactModel;
using haptic::Device;
using haptic::ForceSource;
using haptic::HapticPipeline;
using haptic::HapticSample;
using haptic::LatestValue;
using haptic::ModelGate;
using haptic::monotonic_seconds;
using haptic::ServoConfig;
using haptic::ServoLoop;
using haptic::TimingStats;

namespace {

bool set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

void sleep_until(double epoch, double t) {
  const double now = monotonic_seconds() - epoch;
  if (t > now) std::this_thread::sleep_for(std::chrono::duration<double>(t - now));
}

// The CPUs this process may run on.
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

// Touches the stack pages the servo thread will use, so the first ticks take no page fault.
[[gnu::noinline]] void prefault_stack() {
  volatile char buffer[128 * 1024];
  for (std::size_t i = 0; i < sizeof buffer; i += 4096) buffer[i] = 0;
}

// /proc/thread-self/schedstat: ns on a CPU, ns waiting runnable on a run queue, time slices.
double runqueue_ms_of_this_thread() {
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

// Steal and total jiffies of all CPUs (/proc/stat's first line).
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

void write_csv_header(std::ostream& out) {
  out << "time_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,proxy_x_mm,proxy_y_mm,proxy_z_mm,contact,depth_mm,"
         "force_x_N,force_y_N,force_z_N,requested_x_N,requested_y_N,requested_z_N,model_age_s,"
         "model_sequence,watchdog,lateness_us,compute_us,paper_collision,roark_force\n";
}

void write_csv_row(std::ostream& out, const HapticSample& s) {
  char line[512];
  const int n = std::snprintf(
      line, sizeof line,
      "%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.6f,%llu,%d,%."
      "1f,%.2f,%d,%d\n",
      s.time, s.stylus.x(), s.stylus.y(), s.stylus.z(), s.proxy.x(), s.proxy.y(), s.proxy.z(),
      s.contact ? 1 : 0, s.depth, s.force.x(), s.force.y(), s.force.z(), s.requested.x(), s.requested.y(),
      s.requested.z(), std::isfinite(s.model_age) ? s.model_age : -1.0,
      static_cast<unsigned long long>(s.model_sequence), s.watchdog ? 1 : 0, s.lateness_us, s.compute_us,
      s.collision == CollisionMode::paper ? 1 : 0, s.force_source == ForceSource::roark ? 1 : 0);
  out.write(line, n);
}

// What the model thread publishes for the viewer.
struct ViewSurface {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> tracked;
  std::vector<std::uint8_t> tracked_valid;
  std::uint64_t sequence = 0;
  double refresh_ms = 0;
};

// What the logger thread publishes for the viewer (plain values).
struct ViewStatus {
  HapticSample last;
  double vision_fps = 0, fem_hz = 0, haptic_hz = 0;
  std::uint64_t ticks = 0, late = 0, missed = 0, frames = 0, frames_invalid = 0, solves = 0;
};

}  // namespace

struct SessionRunner::Impl {
  Device& device;
  ModelStage& model;
  SessionConfig cfg;
  StampedFrames stand_in;
  FrameSource& source;
  std::ostream* progress;
  std::ofstream log;
  double epoch = 0;

  ContactModel first;
  ModelGate gate;
  std::unique_ptr<LatestValue<ContactModel>> models;
  LatestValue<ContactFeedback> feedback;
  std::unique_ptr<LatestValue<TrackedFrame>> frames;
  std::unique_ptr<HapticPipeline> pipeline;
  std::unique_ptr<ServoLoop> loop;
  std::atomic<bool> stop{false};

  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> node_ids;
  LatestValue<ViewSurface> view_surface;
  LatestValue<ViewStatus> view_status;

  std::atomic<std::uint64_t> models_published{0};  // by the model thread, for the measured FEM rate
  std::atomic<std::uint64_t> frame_count{0}, frames_invalid{0}, frames_skipped{0}, solves{0};
  double track_sum = 0, track_max = 0, solve_sum = 0, solve_max = 0;  // owned by their thread
  std::uint64_t contact_ticks = 0;
  std::uint64_t mode_switches = 0;  // logger thread
  bool have_mode = false;
  CollisionMode last_collision = CollisionMode::robust;
  ForceSource last_force = ForceSource::fem;
  std::atomic<int> fifo_threads{0};
  bool memory_locked = false;
  double steal0 = 0, total0 = 0;
  bool have_jiffies = false;
  // Servo thread placement and stalls, written by the servo thread before loop_done is set.
  std::string servo_cpu = "not pinned";
  bool slack = false;
  double runqueue_ms = -1;
  std::uint64_t nivcsw = 0;
  std::vector<int> worker_cpus;

  // Stall probe (its thread) and the servo's late/missed windows (the logger thread).
  struct Window {
    double begin, end;
    bool missed;
  };
  std::vector<std::pair<double, double>> probe_gaps;  // [begin, end) s, session clock
  std::uint64_t probe_gaps_dropped = 0;
  std::vector<Window> servo_windows;
  std::thread probe_thread;
  bool probe_ran = false;
  std::atomic<bool> probe_stop{false};

  std::mutex error_mutex;
  std::exception_ptr error;
  std::thread vision_thread, model_thread, servo_thread, logger_thread;
  bool joined = false;
  SessionSummary summary;

  Impl(Device& d, ModelStage& m, SessionConfig c, FrameSource* f, std::ostream* p)
      : device(d), model(m), cfg(std::move(c)), source(f ? *f : stand_in), progress(p) {}

  void fail(std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = e;
    }
    stop = true;
  }
  bool dropped_out(double t) const {
    return t >= cfg.dropout_start && t < cfg.dropout_start + cfg.dropout_length;
  }
};

SessionRunner::SessionRunner(Device& device, ModelStage& model, SessionConfig config, FrameSource* frames,
                             std::ostream* progress)
    : impl_(std::make_unique<Impl>(device, model, std::move(config), frames, progress)) {}

SessionRunner::~SessionRunner() {
  if (started_ && !impl_->joined) {
    stop();
    try {
      wait();
    } catch (...) {  // a destructor does not throw; wait() reports errors to callers who ask
    }
  }
}

void SessionRunner::stop() { impl_->stop = true; }

void SessionRunner::start() {
  if (started_) throw std::logic_error("SessionRunner::start called twice");
  Impl& s = *impl_;
  const SessionConfig& cfg = s.cfg;
  if (!(cfg.duration >= 0 && cfg.duration <= 24 * 3600))
    throw std::invalid_argument("--duration " + std::to_string(cfg.duration) + ": must lie in (0, 86400] s");
  if (!(cfg.camera_rate >= 1 && cfg.camera_rate <= 1000) || !(cfg.fem_rate >= 1 && cfg.fem_rate <= 1000))
    throw std::invalid_argument("session: camera and FEM rates must lie in [1, 1000] Hz");
  if (!cfg.log.empty()) {
    s.log.open(cfg.log);
    if (!s.log) throw std::runtime_error(cfg.log.string() + ": cannot open the log for writing");
    write_csv_header(s.log);
  }
  s.summary.device = s.device.name();
  s.summary.model = s.model.name();
  s.summary.vision = s.source.name();

  // Frame 0 and the first model size every buffer of the slots before any thread starts.
  TrackedFrame frame0;
  s.source.track(0, 0, frame0);
  frame0.time = 0;
  frame0.sequence = 0;
  if (!frame0.valid) throw std::runtime_error("session: the first tracked frame is flagged invalid");
  if (!s.model.update(frame0, ContactFeedback{}, 1, s.first) || !s.gate.admit(true, s.first))
    throw std::runtime_error("session: the first model is not valid");
  if (cfg.pipeline.collision == CollisionMode::paper && s.first.paper_nodes.size() < 3)
    throw std::invalid_argument("--collision paper: the model stage '" + s.model.name() +
                                "' names fewer than 3 nodes for the paper's test");
  if (cfg.pipeline.force_source == ForceSource::roark && !s.first.roark_valid)
    throw std::invalid_argument("--force roark: the model stage '" + s.model.name() + "' has no Roark plate");
  s.models = std::make_unique<LatestValue<ContactModel>>(s.first);
  s.models->publish(s.first);
  s.frames = std::make_unique<LatestValue<TrackedFrame>>(frame0);
  s.triangles = s.first.surface.triangles;
  s.node_ids = s.first.surface.node_ids;
  ViewSurface v0;
  v0.positions = s.first.surface.positions;
  v0.tracked = frame0.points;
  v0.tracked_valid = frame0.point_valid;
  v0.sequence = 1;
  s.view_surface.publish(v0);

  ServoConfig servo = cfg.servo;
  s.epoch = servo.epoch = monotonic_seconds();
  // The loop checks its config before the device is opened, so a bad rate leaves the device closed.
  s.pipeline = std::make_unique<HapticPipeline>(s.device.limits(), cfg.pipeline, 1 / servo.rate);
  s.loop = std::make_unique<ServoLoop>(s.device, *s.pipeline, *s.models, servo, &s.feedback);
  s.device.open();

  // Page faults stall a real-time thread: lock the process in memory when permitted.
  // Not under AddressSanitizer: its shadow memory is terabytes of reserved address space.
#if defined(__SANITIZE_ADDRESS__)
  s.memory_locked = false;
#else
  s.memory_locked = servo.realtime && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
#endif
  s.have_jiffies = cpu_jiffies(s.steal0, s.total0);
  const std::vector<int> cpus = allowed_cpus();
  const bool pin = cfg.pin_cpus && cpus.size() >= 2;
  int servo_cpu = -1;
  if (pin) {
    servo_cpu = cpus.back();
    s.worker_cpus.assign(cpus.begin(), cpus.end() - 1);
  } else {
    s.servo_cpu = cfg.pin_cpus ? "not pinned (" + std::to_string(cpus.size()) + " CPU available)"
                               : "not pinned (pinning off)";
  }
  const double epoch = s.epoch;
  const double duration = cfg.duration > 0 ? cfg.duration : 24 * 3600.0;

  if (cfg.stall_probe && servo_cpu >= 0) {  // meaningful only on the servo thread's own CPU
    s.probe_gaps.reserve(1 << 17);
    s.probe_ran = true;
    s.probe_thread = std::thread([&s, servo_cpu, epoch] {
      pin_to({servo_cpu});
      sched_param p{};
      pthread_setschedparam(pthread_self(), SCHED_IDLE, &p);  // runs only when the CPU is idle
      double prev = monotonic_seconds();
      while (!s.probe_stop.load(std::memory_order_relaxed)) {
        const double now = monotonic_seconds();
        if (now - prev > 0.5e-3) {
          if (s.probe_gaps.size() < s.probe_gaps.capacity())
            s.probe_gaps.emplace_back(prev - epoch, now - epoch);
          else
            ++s.probe_gaps_dropped;
        }
        prev = now;
      }
    });
  }
  s.servo_thread = std::thread([this, &s, servo_cpu, duration] {
    if (servo_cpu >= 0) {
      char text[160];
      int n = std::snprintf(text, sizeof text, "CPU %d (pinned; vision/FEM/logger on", servo_cpu);
      for (int c : s.worker_cpus)
        if (n > 0 && n < 140)
          n += std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), " %d", c);
      if (n > 0 && n < 150) std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), ")");
      s.servo_cpu = pin_to({servo_cpu}) ? text : "not pinned (sched_setaffinity refused)";
    }
    // The kernel's default 50 us timer slack would delay every clock_nanosleep wake-up.
    s.slack = prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0;
    prefault_stack();
    const double rq0 = runqueue_ms_of_this_thread();
    const std::uint64_t iv0 = involuntary_switches();
    try {
      s.loop->run(duration, &s.stop);
    } catch (...) {
      s.fail(std::current_exception());
    }
    const double rq1 = runqueue_ms_of_this_thread();
    s.runqueue_ms = rq0 >= 0 && rq1 >= 0 ? rq1 - rq0 : -1;
    s.nivcsw = involuntary_switches() - iv0;
    loop_done_.store(true, std::memory_order_release);
  });

  s.vision_thread = std::thread([&s, epoch, servo] {
    pin_to(s.worker_cpus);
    if (servo.realtime && set_fifo(std::max(1, servo.priority - 30))) ++s.fifo_threads;
    try {
      for (std::uint64_t k = 1; !s.stop;) {
        const double t = static_cast<double>(k) / s.cfg.camera_rate;
        sleep_until(epoch, t);
        if (s.stop) break;
        const double t0 = monotonic_seconds();
        TrackedFrame& f = s.frames->back();
        s.source.track(k, t, f);
        f.time = t;
        f.sequence = k;
        if (s.dropped_out(t)) f.valid = false;
        const bool valid = f.valid;
        s.frames->publish();
        const double now = monotonic_seconds();
        const double ms = (now - t0) * 1e3;
        s.track_sum += ms;
        s.track_max = std::max(s.track_max, ms);
        s.frame_count.fetch_add(1, std::memory_order_relaxed);
        if (!valid) s.frames_invalid.fetch_add(1, std::memory_order_relaxed);
        // Tracking that ran past the next frame skips the frames it missed (camera frames are not
        // queued: the newest one counts).
        const auto next = std::max<std::uint64_t>(
            k + 1, static_cast<std::uint64_t>(std::floor((now - epoch) * s.cfg.camera_rate)) + 1);
        s.frames_skipped.fetch_add(next - k - 1, std::memory_order_relaxed);
        k = next;
      }
    } catch (...) {
      s.fail(std::current_exception());
    }
  });

  s.model_thread = std::thread([&s, epoch, servo] {
    pin_to(s.worker_cpus);
    if (servo.realtime && set_fifo(std::max(1, servo.priority - 40))) ++s.fifo_threads;
    std::uint64_t seq = 2;
    try {
      for (std::uint64_t k = 1; !s.stop;) {
        sleep_until(epoch, (static_cast<double>(k) + 0.5) / s.cfg.fem_rate);  // between frames
        if (s.stop) break;
        const double now0 = monotonic_seconds();
        k = std::max<std::uint64_t>(k + 1, static_cast<std::uint64_t>((now0 - epoch) * s.cfg.fem_rate) + 1);
        if (!s.frames->take()) continue;  // no new frame: nothing to solve
        const TrackedFrame& f = s.frames->current();
        s.feedback.take();
        const double t0 = monotonic_seconds();
        ContactModel& back = s.models->back();
        const bool ok = f.valid && s.model.update(f, s.feedback.current(), seq, back);
        if (s.gate.admit(ok, back)) {  // an invalid frame leaves the last good model in force
          ViewSurface& v = s.view_surface.back();
          v.positions = back.surface.positions;
          v.tracked = f.points;
          v.tracked_valid = f.point_valid;
          v.sequence = seq;
          v.refresh_ms = (monotonic_seconds() - t0) * 1e3;
          s.models->publish();
          s.view_surface.publish();
          s.models_published.fetch_add(1, std::memory_order_relaxed);
          ++seq;
        }
        const double ms = (monotonic_seconds() - t0) * 1e3;
        s.solves.fetch_add(1, std::memory_order_relaxed);
        s.solve_sum += ms;
        s.solve_max = std::max(s.solve_max, ms);
      }
    } catch (...) {
      s.fail(std::current_exception());
    }
  });

  const double spin = servo.spin_time;
  s.logger_thread = std::thread([this, &s, epoch, spin] {
    pin_to(s.worker_cpus);
    ViewStatus status;
    double prev_start = -1;
    double next_report = 1, next_rate = 0.5, rate_t = 0;
    std::uint64_t rate_ticks = 0, rate_frames = 0, rate_solves = 0;
    for (bool last = false; !last;) {
      last = loop_done_.load(std::memory_order_acquire);
      if (!last) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      s.loop->log().drain([&](const HapticSample& x) {
        s.contact_ticks += x.contact ? 1 : 0;
        if (!s.have_mode) {
          s.summary.collision_start = to_string(x.collision);
          s.summary.force_start = to_string(x.force_source);
          s.have_mode = true;
        } else if (x.collision != s.last_collision || x.force_source != s.last_force) {
          ++s.mode_switches;
        }
        s.last_collision = x.collision;
        s.last_force = x.force_source;
        if (s.log) write_csv_row(s.log, x);
        const double started = x.time + x.lateness_us * 1e-6;
        if (std::abs(x.lateness_us) > 200) {
          ++status.late;
          s.servo_windows.push_back({x.time - spin, started, false});
        }
        if (prev_start >= 0 && started - prev_start > 2e-3) {
          ++status.missed;
          s.servo_windows.push_back({prev_start, started, true});
        }
        prev_start = started;
        ++status.ticks;
        status.last = x;
      });
      const double t = monotonic_seconds() - epoch;
      status.frames = s.frame_count.load(std::memory_order_relaxed);
      status.frames_invalid = s.frames_invalid.load(std::memory_order_relaxed);
      status.solves = s.solves.load(std::memory_order_relaxed);
      if (t >= next_rate) {
        const double dt = t - rate_t;
        status.haptic_hz = static_cast<double>(status.ticks - rate_ticks) / dt;
        status.vision_fps = static_cast<double>(status.frames - rate_frames) / dt;
        status.fem_hz =
            static_cast<double>(s.models_published.load(std::memory_order_relaxed) - rate_solves) / dt;
        rate_t = t;
        rate_ticks = status.ticks;
        rate_frames = status.frames;
        rate_solves = s.models_published.load(std::memory_order_relaxed);
        next_rate = t + 0.5;
      }
      s.view_status.publish(status);
      if (s.progress && t >= next_report) {
        *s.progress << "session: " << static_cast<int>(t) << " s, " << status.ticks << " ticks ("
                    << status.late << " late), " << status.frames << " frames, " << status.solves
                    << " refreshes; vision " << status.vision_fps << " fps, FEM " << status.fem_hz
                    << " Hz, haptic " << status.haptic_hz << " Hz\n";
        next_report += 1;
      }
    }
  });
  started_ = true;
}

bool SessionRunner::set_collision(CollisionMode mode) {
  Impl& s = *impl_;
  if (!started_) {
    s.cfg.pipeline.collision = mode;
    return true;
  }
  if (mode == CollisionMode::paper && s.first.paper_nodes.size() < 3) return false;
  s.pipeline->set_collision(mode);
  return true;
}

bool SessionRunner::set_force_source(ForceSource source) {
  Impl& s = *impl_;
  if (!started_) {
    s.cfg.pipeline.force_source = source;
    return true;
  }
  if (source == ForceSource::roark && !s.first.roark_valid) return false;
  s.pipeline->set_force_source(source);
  return true;
}

bool SessionRunner::snapshot(SessionSnapshot& out) {
  if (!started_) return false;
  Impl& s = *impl_;
  s.view_surface.take();
  s.view_status.take();
  const ViewSurface& v = s.view_surface.current();
  const ViewStatus& st = s.view_status.current();
  out.surface = v.positions;
  if (out.triangles.size() != s.triangles.size()) out.triangles = s.triangles;
  if (out.node_ids.size() != s.node_ids.size()) out.node_ids = s.node_ids;
  out.model_sequence = v.sequence;
  out.tracked = v.tracked;
  out.tracked_valid = v.tracked_valid;
  out.refresh_ms_last = v.refresh_ms;
  const HapticSample& x = st.last;
  out.time = x.time;
  out.stylus = x.stylus;
  out.proxy = x.proxy;
  out.force = x.force;
  out.requested = x.requested;
  out.contact = x.contact;
  out.depth = x.depth;
  out.model_age = x.model_age;
  out.watchdog = x.watchdog;
  out.collision = x.collision;
  out.force_source = x.force_source;
  out.vision_fps = st.vision_fps;
  out.fem_hz = st.fem_hz;
  out.haptic_hz = st.haptic_hz;
  out.ticks = st.ticks;
  out.ticks_late = st.late;
  out.ticks_missed = st.missed;
  out.frames = st.frames;
  out.frames_invalid = st.frames_invalid;
  out.solves = st.solves;
  out.running = running();
  return true;
}

SessionSummary SessionRunner::wait() {
  if (!started_) throw std::logic_error("SessionRunner::wait before start");
  Impl& s = *impl_;
  if (!s.joined) {
    s.servo_thread.join();
    s.stop = true;
    s.vision_thread.join();
    s.model_thread.join();
    s.logger_thread.join();
    s.probe_stop = true;
    if (s.probe_thread.joinable()) s.probe_thread.join();
    s.joined = true;
    s.device.close();
    if (s.memory_locked) munlockall();
    SessionSummary& r = s.summary;
    r.timing = s.loop->stats();
    r.duration = monotonic_seconds() - s.epoch;
    if (s.cfg.duration > 0) r.duration = std::min(r.duration, s.cfg.duration);
    r.frames = s.frame_count.load();
    r.frames_invalid = s.frames_invalid.load();
    r.frames_skipped = s.frames_skipped.load();
    r.track_ms_mean = r.frames ? s.track_sum / static_cast<double>(r.frames) : 0;
    r.track_ms_max = s.track_max;
    r.solves = s.solves.load();
    r.models_rejected = s.gate.rejected();
    r.solve_ms_mean = r.solves ? s.solve_sum / static_cast<double>(r.solves) : 0;
    r.solve_ms_max = s.solve_max;
    r.contact_ticks = s.contact_ticks;
    r.mode_switches = s.mode_switches;
    r.collision_end = to_string(s.last_collision);
    r.force_end = to_string(s.last_force);
    if (!s.have_mode) {
      r.collision_start = r.collision_end = to_string(s.cfg.pipeline.collision);
      r.force_start = r.force_end = to_string(s.cfg.pipeline.force_source);
    }
    r.worker_fifo = s.fifo_threads.load() == 2;
    r.memory_locked = s.memory_locked;
    r.servo_cpu = s.servo_cpu;
    r.timer_slack_1ns = s.slack;
    r.servo_runqueue_ms = s.runqueue_ms;
    r.servo_involuntary_switches = s.nivcsw;
    double steal1 = 0, total1 = 0;
    if (s.have_jiffies && cpu_jiffies(steal1, total1) && total1 > s.total0)
      r.steal_fraction = (steal1 - s.steal0) / (total1 - s.total0);
    const TimingStats& t = r.timing;
    std::int64_t long_gaps = 0;
    if (s.probe_ran) {
      r.probe_stalls = static_cast<std::int64_t>(s.probe_gaps.size() + s.probe_gaps_dropped);
      double stalled = 0;
      for (const auto& [b, e] : s.probe_gaps) {
        r.probe_stall_ms_max = std::max(r.probe_stall_ms_max, (e - b) * 1e3);
        stalled += e - b;
      }
      r.probe_stalled_fraction = r.duration > 0 ? std::min(1.0, stalled / r.duration) : -1;
      // A window counts as a CPU stall when the spinner was off the CPU for at least half of it.
      r.late_in_cpu_stall = r.missed_in_cpu_stall = 0;
      for (const Impl::Window& w : s.servo_windows) long_gaps += w.missed && w.end - w.begin > 0.05;
      std::size_t g = 0;
      for (const Impl::Window& w : s.servo_windows) {
        while (g < s.probe_gaps.size() && s.probe_gaps[g].second < w.begin) ++g;
        double covered = 0;
        for (std::size_t h = g; h < s.probe_gaps.size() && s.probe_gaps[h].first < w.end; ++h)
          covered += std::max(
              0.0, std::min(w.end, s.probe_gaps[h].second) - std::max(w.begin, s.probe_gaps[h].first));
        if (covered >= 0.5 * (w.end - w.begin)) ++(w.missed ? r.missed_in_cpu_stall : r.late_in_cpu_stall);
      }
    }
    if (t.ticks_missed == 0 && t.ticks_late == 0) {
      r.missed_reason = "no tick late or missed";
    } else {
      char why[1024];
      const int n = std::snprintf(
          why, sizeof why,
          "%llu late, %llu missed (period over 2 ms, longest %.0f us): the servo thread's compute p99.9 is "
          "%.1f us, so the time was lost outside the loop's code: it waited %.1f ms runnable on a run queue "
          "(%llu preemptions; %s, %s); /proc/stat steal %.1f %% of all CPU time",
          static_cast<unsigned long long>(t.ticks_late), static_cast<unsigned long long>(t.ticks_missed),
          t.period_us_max, t.compute_us_p999, r.servo_runqueue_ms,
          static_cast<unsigned long long>(r.servo_involuntary_switches), t.scheduling.c_str(),
          r.servo_cpu.c_str(), 100 * std::max(0.0, r.steal_fraction));
      if (r.probe_stalls >= 0 && n > 0 && n < static_cast<int>(sizeof why))
        std::snprintf(
            why + n, sizeof why - static_cast<std::size_t>(n),
            "; an idle (SCHED_IDLE) spinner on the servo CPU was off that CPU during %lld of the late and "
            "%lld "
            "of the missed ticks, while it was off it %.0f %% of the session (%lld stalls over 0.5 ms, "
            "longest "
            "%.1f ms): the CPU was taken by other processes' kernel work (this kernel is PREEMPT_NONE, so a "
            "process inside a system call delays even a SCHED_FIFO wake-up) or by the hypervisor (%lld gaps "
            "over 50 ms, which stop every thread of the VM)",
            static_cast<long long>(r.late_in_cpu_stall), static_cast<long long>(r.missed_in_cpu_stall),
            100 * r.probe_stalled_fraction, static_cast<long long>(r.probe_stalls), r.probe_stall_ms_max,
            static_cast<long long>(long_gaps));
      r.missed_reason = why;
    }
    if (s.log && !s.log.flush()) throw std::runtime_error(s.cfg.log.string() + ": write failed");
  }
  if (s.error) std::rethrow_exception(s.error);
  return s.summary;
}

}  // namespace beatsim::session
