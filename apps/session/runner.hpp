// apps/session/runner.hpp
// A session in the background: start() launches the vision (camera rate), model (FEM rate), servo
// (haptic rate) and logger threads; a viewer thread polls snapshot() at its own rate; stop() or the
// end of the duration ends it and wait() returns the timing summary. The servo loop stays lock-free
// and allocation-free: the viewer reads copies published by the model thread (surface) and the
// logger thread (the newest tick, rates) through wait-free latest-value slots, never the loop's
// own data.
//
// One worker type per thread (apps/session/workers.hpp). Thread placement (apps/session/platform.hpp;
// when config.pin_cpus and there are >= 2 CPUs): the servo thread alone on the last CPU,
// vision/model/logger (and the caller's viewer, which should not be real time) on the others;
// SCHED_FIFO when permitted (servo above the workers), timer slack 1 ns, a prefaulted stack and
// mlockall. The summary states what was granted and what stalled the servo thread.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <thread>
#include <vector>

#include "apps/session/session.hpp"

namespace beatsim::session {

// What a viewer shows, copied out of the session (the viewer side may allocate).
struct SessionSnapshot {
  double time = 0;  // s, session clock of the newest logged tick
  // The contact model's surface as the newest published solve left it (world, mm): deformed
  // positions, fixed topology, the mesh node id of each vertex.
  std::vector<Eigen::Vector3d> surface;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> node_ids;
  std::uint64_t model_sequence = 0;  // of that surface
  // The tracked points of the frame behind it (empty for scripted motion) and their validity.
  std::vector<Eigen::Vector3d> tracked;
  std::vector<std::uint8_t> tracked_valid;
  // The newest servo tick.
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();     // mm
  Eigen::Vector3d proxy = Eigen::Vector3d::Zero();      // mm, on the surface while in contact
  Eigen::Vector3d force = Eigen::Vector3d::Zero();      // N sent to the device
  Eigen::Vector3d requested = Eigen::Vector3d::Zero();  // N before safety
  bool contact = false;
  double depth = 0;       // mm
  double model_age = 0;   // s, age of the model in force at that tick
  bool watchdog = false;  // the watchdog holds the force at (or ramps it to) zero
  // What the loop ran at that tick (it follows set_collision / set_force_source within a tick).
  haptic::CollisionMode collision = haptic::CollisionMode::robust;
  haptic::ForceSource force_source = haptic::ForceSource::fem;
  // Measured rates over the last ~0.5 s.
  double vision_fps = 0, fem_hz = 0, haptic_hz = 0;
  double refresh_ms_last = 0;  // duration of the newest model refresh
  std::uint64_t ticks = 0, ticks_late = 0, ticks_missed = 0;
  std::uint64_t frames = 0, frames_invalid = 0, solves = 0;
  bool running = false;
};

class SessionRunner {
 public:
  // device, model and frames (null: the stamped stand-in) must outlive the runner. config.duration
  // 0 runs until stop(). progress (once a second, from the logger thread) may be null.
  SessionRunner(haptic::Device& device, ModelStage& model, SessionConfig config,
                FrameSource* frames = nullptr, std::ostream* progress = nullptr);
  ~SessionRunner();  // stops and joins
  SessionRunner(const SessionRunner&) = delete;
  SessionRunner& operator=(const SessionRunner&) = delete;

  // First model refresh (sizes every buffer), opens the device, starts the threads. Throws
  // std::invalid_argument for a bad config, std::runtime_error for a first model that fails or an
  // unwritable log. Call once.
  void start();
  // Asks every thread to finish (the servo loop ends at its next tick). Non-blocking.
  void stop();
  // False once the servo loop has ended (duration reached or stop()).
  bool running() const;
  // Blocks until the servo loop ends, joins every thread, closes the device; returns the summary.
  // Throws what a worker thread threw (e.g. the frame source failed). Idempotent.
  SessionSummary wait();
  // Run-time switches of the servo loop (wait-free; the loop takes them at its next tick, the
  // force cross-fades over PipelineConfig::switch_ramp_time). Before start() they set the initial
  // mode. Return false (and change nothing) when the model stage cannot serve the mode: fewer than
  // 3 paper nodes, or no Roark plate.
  bool set_collision(haptic::CollisionMode mode);
  bool set_force_source(haptic::ForceSource source);
  // Non-blocking: copies the newest published state into out; false before start(). Call it from
  // one viewer thread only (it is the consumer side of two latest-value slots).
  bool snapshot(SessionSnapshot& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool started_ = false;
};

// Runs a session with the stamped stand-in as vision when frames is null; progress (once a second) goes to
// `progress` when not null. Throws std::invalid_argument for bad rates or durations, std::runtime_error when
// the log cannot be written.
SessionSummary run_session(haptic::Device& device, ModelStage& model, const SessionConfig& config,
                           std::ostream* progress, FrameSource* frames = nullptr);

}  // namespace beatsim::session
