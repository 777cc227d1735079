#include "apps/session/runner.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <stdexcept>

#include "apps/session/platform.hpp"
#include "apps/session/tick_log.hpp"
#include "apps/session/workers.hpp"
#include "haptic/latest_value.hpp"
#include "haptic/safety.hpp"

namespace beatsim::session {

using haptic::ContactFeedback;
using haptic::ContactModel;
using haptic::LatestValue;
using haptic::monotonic_seconds;

struct SessionRunner::Impl {
  haptic::Device& device;
  ModelStage& model;
  SessionConfig cfg;
  StampedFrames stand_in;
  FrameSource& source;
  std::ostream* progress;
  std::ofstream log;
  SessionControl control;

  ContactModel first;
  haptic::ModelGate gate;
  std::unique_ptr<LatestValue<ContactModel>> models;
  LatestValue<ContactFeedback> feedback;
  std::unique_ptr<LatestValue<TrackedFrame>> frames;
  std::unique_ptr<haptic::HapticPipeline> pipeline;
  std::unique_ptr<haptic::ServoLoop> loop;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> node_ids;
  LatestValue<ViewSurface> view_surface;
  LatestValue<ViewStatus> view_status;

  std::unique_ptr<VisionWorker> vision;
  std::unique_ptr<ModelWorker> modeler;
  std::unique_ptr<ServoWorker> servo;
  std::unique_ptr<LoggerWorker> logger;
  std::thread vision_thread, model_thread, servo_thread, logger_thread;
  platform::StallProbe probe;

  std::atomic<int> fifo_threads{0};
  bool memory_locked = false;
  double steal0 = 0, total0 = 0;
  bool have_jiffies = false;
  int servo_cpu = -1;
  std::vector<int> worker_cpus;
  std::string unpinned_reason;
  bool joined = false;
  SessionSummary summary;

  Impl(haptic::Device& d, ModelStage& m, SessionConfig c, FrameSource* f, std::ostream* p)
      : device(d), model(m), cfg(std::move(c)), source(f ? *f : stand_in), progress(p) {}

  void check_config();
  void first_model();
  void build_loop();
  void place_threads();
  void spawn();
  // A worker thread: on the worker CPUs, SCHED_FIFO at fifo_priority when real time, its body's
  // exception handed to the control.
  template <class Body>
  std::thread worker(int fifo_priority, Body body);
  void summarize();
  void attribute_stalls();
  void explain_lateness();
};

void SessionRunner::Impl::check_config() {
  if (!(cfg.duration >= 0 && cfg.duration <= 24 * 3600))
    throw std::invalid_argument("--duration " + std::to_string(cfg.duration) + ": must lie in (0, 86400] s");
  if (!(cfg.camera_rate >= 1 && cfg.camera_rate <= 1000) || !(cfg.fem_rate >= 1 && cfg.fem_rate <= 1000))
    throw std::invalid_argument("session: camera and FEM rates must lie in [1, 1000] Hz");
  if (!cfg.log.empty()) {
    log.open(cfg.log);
    if (!log) throw std::runtime_error(cfg.log.string() + ": cannot open the log for writing");
    write_tick_log_header(log);
  }
  summary.device = device.name();
  summary.model = model.name();
  summary.vision = source.name();
}

// Frame 0 and the first model size every buffer of the slots before any thread starts.
void SessionRunner::Impl::first_model() {
  TrackedFrame frame0;
  source.track(0, 0, frame0);
  frame0.time = 0;
  frame0.sequence = 0;
  if (!frame0.valid) throw std::runtime_error("session: the first tracked frame is flagged invalid");
  if (!model.update(frame0, ContactFeedback{}, 1, first) || !gate.admit(true, first))
    throw std::runtime_error("session: the first model is not valid");
  if (cfg.pipeline.collision == haptic::CollisionMode::paper && first.paper_nodes.size() < 3)
    throw std::invalid_argument("--collision paper: the model stage '" + model.name() +
                                "' names fewer than 3 nodes for the paper's test");
  if (cfg.pipeline.force_source == haptic::ForceSource::roark && !first.roark_valid)
    throw std::invalid_argument("--force roark: the model stage '" + model.name() + "' has no Roark plate");
  models = std::make_unique<LatestValue<ContactModel>>(first);
  models->publish(first);
  frames = std::make_unique<LatestValue<TrackedFrame>>(frame0);
  triangles = first.surface.triangles;
  node_ids = first.surface.node_ids;
  ViewSurface v0;
  v0.positions = first.surface.positions;
  v0.tracked = frame0.points;
  v0.tracked_valid = frame0.point_valid;
  v0.sequence = 1;
  view_surface.publish(v0);
}

void SessionRunner::Impl::build_loop() {
  haptic::ServoConfig servo_cfg = cfg.servo;
  control.epoch = servo_cfg.epoch = monotonic_seconds();
  // The loop checks its config before the device is opened, so a bad rate leaves the device closed.
  pipeline = std::make_unique<haptic::HapticPipeline>(device.limits(), cfg.pipeline, 1 / servo_cfg.rate);
  loop = std::make_unique<haptic::ServoLoop>(device, *pipeline, *models, servo_cfg, &feedback);
  device.open();
  memory_locked = platform::lock_memory(servo_cfg.realtime);
  have_jiffies = platform::cpu_jiffies(steal0, total0);
}

// The servo thread alone on the last CPU, the others on the rest (with >= 2 CPUs and pinning on).
void SessionRunner::Impl::place_threads() {
  const std::vector<int> cpus = platform::allowed_cpus();
  if (cfg.pin_cpus && cpus.size() >= 2) {
    servo_cpu = cpus.back();
    worker_cpus.assign(cpus.begin(), cpus.end() - 1);
  } else {
    unpinned_reason = cfg.pin_cpus ? "not pinned (" + std::to_string(cpus.size()) + " CPU available)"
                                   : "not pinned (pinning off)";
  }
}

template <class Body>
std::thread SessionRunner::Impl::worker(int fifo_priority, Body body) {
  return std::thread([this, fifo_priority, body] {
    platform::pin_to(worker_cpus);
    if (fifo_priority > 0 && platform::set_fifo(fifo_priority)) ++fifo_threads;
    try {
      body();
    } catch (...) {
      control.fail(std::current_exception());
    }
  });
}

void SessionRunner::Impl::spawn() {
  const double duration = cfg.duration > 0 ? cfg.duration : 24 * 3600.0;
  vision = std::make_unique<VisionWorker>(source, *frames, cfg, control);
  modeler =
      std::make_unique<ModelWorker>(model, gate, *frames, feedback, *models, view_surface, cfg, control);
  servo = std::make_unique<ServoWorker>(*loop, duration, control);
  logger =
      std::make_unique<LoggerWorker>(*loop, *vision, *modeler, view_status, log.is_open() ? &log : nullptr,
                                     progress, cfg.servo.spin_time, control);
  if (servo_cpu < 0) servo->placement = unpinned_reason;
  // The idle spinner is meaningful only on the servo thread's own CPU.
  if (cfg.stall_probe && servo_cpu >= 0) probe.start(servo_cpu, control.epoch);
  servo_thread = std::thread([this] { servo->run(servo_cpu, worker_cpus); });
  const bool rt = cfg.servo.realtime;
  const int priority = cfg.servo.priority;
  vision_thread = worker(rt ? std::max(1, priority - 30) : 0, [this] { vision->run(); });
  model_thread = worker(rt ? std::max(1, priority - 40) : 0, [this] { modeler->run(); });
  logger_thread = worker(0, [this] { logger->run(); });
}

SessionRunner::SessionRunner(haptic::Device& device, ModelStage& model, SessionConfig config,
                             FrameSource* frames, std::ostream* progress)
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

void SessionRunner::stop() { impl_->control.stop = true; }

bool SessionRunner::running() const {
  return started_ && !impl_->control.loop_done.load(std::memory_order_acquire);
}

void SessionRunner::start() {
  if (started_) throw std::logic_error("SessionRunner::start called twice");
  Impl& s = *impl_;
  s.check_config();
  s.first_model();
  s.build_loop();
  s.place_threads();
  s.spawn();
  started_ = true;
}

bool SessionRunner::set_collision(haptic::CollisionMode mode) {
  Impl& s = *impl_;
  if (!started_) {
    s.cfg.pipeline.collision = mode;
    return true;
  }
  if (mode == haptic::CollisionMode::paper && s.first.paper_nodes.size() < 3) return false;
  s.pipeline->set_collision(mode);
  return true;
}

bool SessionRunner::set_force_source(haptic::ForceSource source) {
  Impl& s = *impl_;
  if (!started_) {
    s.cfg.pipeline.force_source = source;
    return true;
  }
  if (source == haptic::ForceSource::roark && !s.first.roark_valid) return false;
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
  const haptic::HapticSample& x = st.last;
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

void SessionRunner::Impl::summarize() {
  SessionSummary& r = summary;
  r.timing = loop->stats();
  r.duration = monotonic_seconds() - control.epoch;
  if (cfg.duration > 0) r.duration = std::min(r.duration, cfg.duration);
  r.frames = vision->frames.load();
  r.frames_invalid = vision->invalid.load();
  r.frames_skipped = vision->skipped.load();
  r.track_ms_mean = r.frames ? vision->track_ms_sum / static_cast<double>(r.frames) : 0;
  r.track_ms_max = vision->track_ms_max;
  r.solves = modeler->solves.load();
  r.models_rejected = gate.rejected();
  r.solve_ms_mean = r.solves ? modeler->solve_ms_sum / static_cast<double>(r.solves) : 0;
  r.solve_ms_max = modeler->solve_ms_max;
  r.contact_ticks = logger->contact_ticks;
  r.mode_switches = logger->mode_switches;
  const bool logged = logger->have_mode;
  r.collision_start = to_string(logged ? logger->first_collision : cfg.pipeline.collision);
  r.force_start = to_string(logged ? logger->first_force : cfg.pipeline.force_source);
  r.collision_end = to_string(logged ? logger->last_collision : cfg.pipeline.collision);
  r.force_end = to_string(logged ? logger->last_force : cfg.pipeline.force_source);
  r.worker_fifo = fifo_threads.load() == 2;
  r.memory_locked = memory_locked;
  r.servo_cpu = servo->placement;
  r.timer_slack_1ns = servo->timer_slack;
  r.servo_runqueue_ms = servo->runqueue_ms;
  r.servo_involuntary_switches = servo->involuntary_switches;
  double steal1 = 0, total1 = 0;
  if (have_jiffies && platform::cpu_jiffies(steal1, total1) && total1 > total0)
    r.steal_fraction = (steal1 - steal0) / (total1 - total0);
}

// A late or missed tick counts as a CPU stall when the idle spinner was off the servo CPU for at
// least half of its window.
void SessionRunner::Impl::attribute_stalls() {
  if (!probe.ran()) return;
  SessionSummary& r = summary;
  const auto& gaps = probe.gaps();
  r.probe_stalls = static_cast<std::int64_t>(gaps.size() + probe.dropped());
  double stalled = 0;
  for (const auto& [b, e] : gaps) {
    r.probe_stall_ms_max = std::max(r.probe_stall_ms_max, (e - b) * 1e3);
    stalled += e - b;
  }
  r.probe_stalled_fraction = r.duration > 0 ? std::min(1.0, stalled / r.duration) : -1;
  r.late_in_cpu_stall = r.missed_in_cpu_stall = 0;
  std::size_t g = 0;
  for (const LoggerWorker::Window& w : logger->windows) {
    while (g < gaps.size() && gaps[g].second < w.begin) ++g;
    double covered = 0;
    for (std::size_t h = g; h < gaps.size() && gaps[h].first < w.end; ++h)
      covered += std::max(0.0, std::min(w.end, gaps[h].second) - std::max(w.begin, gaps[h].first));
    if (covered >= 0.5 * (w.end - w.begin)) ++(w.missed ? r.missed_in_cpu_stall : r.late_in_cpu_stall);
  }
}

void SessionRunner::Impl::explain_lateness() {
  SessionSummary& r = summary;
  const haptic::TimingStats& t = r.timing;
  if (t.ticks_missed == 0 && t.ticks_late == 0) {
    r.missed_reason = "no tick late or missed";
    return;
  }
  std::int64_t long_gaps = 0;
  if (probe.ran())
    for (const LoggerWorker::Window& w : logger->windows) long_gaps += w.missed && w.end - w.begin > 0.05;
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
        "%lld of the missed ticks, while it was off it %.0f %% of the session (%lld stalls over 0.5 "
        "ms, longest %.1f ms): the CPU was taken by other processes' kernel work (this kernel is "
        "PREEMPT_NONE, so a process inside a system call delays even a SCHED_FIFO wake-up) or by "
        "the hypervisor (%lld gaps over 50 ms, which stop every thread of the VM)",
        static_cast<long long>(r.late_in_cpu_stall), static_cast<long long>(r.missed_in_cpu_stall),
        100 * r.probe_stalled_fraction, static_cast<long long>(r.probe_stalls), r.probe_stall_ms_max,
        static_cast<long long>(long_gaps));
  r.missed_reason = why;
}

SessionSummary SessionRunner::wait() {
  if (!started_) throw std::logic_error("SessionRunner::wait before start");
  Impl& s = *impl_;
  if (!s.joined) {
    s.servo_thread.join();
    s.control.stop = true;
    s.vision_thread.join();
    s.model_thread.join();
    s.logger_thread.join();
    s.probe.stop();
    s.joined = true;
    s.device.close();
    if (s.memory_locked) platform::unlock_memory();
    s.summarize();
    s.attribute_stalls();
    s.explain_lateness();
    if (s.log && !s.log.flush()) throw std::runtime_error(s.cfg.log.string() + ": write failed");
  }
  if (s.control.error) std::rethrow_exception(s.control.error);
  return s.summary;
}

SessionSummary run_session(haptic::Device& device, ModelStage& model, const SessionConfig& cfg,
                           std::ostream* progress, FrameSource* frames) {
  if (!(cfg.duration > 0 && cfg.duration <= 24 * 3600))
    throw std::invalid_argument("--duration " + std::to_string(cfg.duration) + ": must lie in (0, 86400] s");
  SessionRunner runner(device, model, cfg, frames, progress);
  runner.start();
  return runner.wait();
}

}  // namespace beatsim::session
