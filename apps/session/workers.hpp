// apps/session/workers.hpp
// The threads of a session, one type each: the vision worker tracks a frame at the camera rate,
// the model worker refreshes the contact model at the FEM rate, the servo worker runs the 1 kHz
// loop, the logger worker drains the loop's per-tick ring (CSV log, counts, rates for the viewer).
// They share only the latest-value slots and the ring; where each runs and at which priority is
// apps/session/platform.hpp's. SessionRunner (apps/session/runner.hpp) owns and joins them.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <exception>
#include <iosfwd>
#include <mutex>
#include <string>
#include <vector>

#include "apps/session/frame_source.hpp"
#include "apps/session/model_stage.hpp"
#include "apps/session/session.hpp"
#include "haptic/latest_value.hpp"
#include "haptic/safety.hpp"
#include "haptic/servo_loop.hpp"

namespace beatsim::session {

// The session clock, the stop request and the first error any worker threw.
struct SessionControl {
  double epoch = 0;  // s on CLOCK_MONOTONIC that is session time 0
  std::atomic<bool> stop{false};
  std::atomic<bool> loop_done{false};  // the servo loop has ended
  std::mutex error_mutex;
  std::exception_ptr error;
  void fail(std::exception_ptr e);  // keeps the first error, asks every worker to stop
};

// What the model worker publishes for the viewer.
struct ViewSurface {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> tracked;
  std::vector<std::uint8_t> tracked_valid;
  std::uint64_t sequence = 0;
  double refresh_ms = 0;
};

// What the logger worker publishes for the viewer (plain values).
struct ViewStatus {
  haptic::HapticSample last;
  double vision_fps = 0, fem_hz = 0, haptic_hz = 0;
  std::uint64_t ticks = 0, late = 0, missed = 0, frames = 0, frames_invalid = 0, solves = 0;
};

class VisionWorker {
 public:
  VisionWorker(FrameSource& source, haptic::LatestValue<TrackedFrame>& slot, const SessionConfig& config,
               SessionControl& control)
      : source_(source), frames_(slot), cfg_(config), control_(control) {}
  void run();  // until stop
  std::atomic<std::uint64_t> frames{0}, invalid{0}, skipped{0};
  double track_ms_sum = 0, track_ms_max = 0;  // read after join

 private:
  bool dropped_out(double t) const;
  FrameSource& source_;
  haptic::LatestValue<TrackedFrame>& frames_;
  const SessionConfig& cfg_;
  SessionControl& control_;
};

class ModelWorker {
 public:
  ModelWorker(ModelStage& stage, haptic::ModelGate& gate, haptic::LatestValue<TrackedFrame>& frames,
              haptic::LatestValue<haptic::ContactFeedback>& feedback,
              haptic::LatestValue<haptic::ContactModel>& models, haptic::LatestValue<ViewSurface>& view,
              const SessionConfig& config, SessionControl& control)
      : stage_(stage),
        gate_(gate),
        frames_(frames),
        feedback_(feedback),
        models_(models),
        view_(view),
        cfg_(config),
        control_(control) {}
  void run();  // until stop
  std::atomic<std::uint64_t> published{0}, solves{0};
  double solve_ms_sum = 0, solve_ms_max = 0;  // read after join

 private:
  void publish(const TrackedFrame& frame, std::uint64_t sequence, double t0);
  ModelStage& stage_;
  haptic::ModelGate& gate_;
  haptic::LatestValue<TrackedFrame>& frames_;
  haptic::LatestValue<haptic::ContactFeedback>& feedback_;
  haptic::LatestValue<haptic::ContactModel>& models_;
  haptic::LatestValue<ViewSurface>& view_;
  const SessionConfig& cfg_;
  SessionControl& control_;
};

class ServoWorker {
 public:
  ServoWorker(haptic::ServoLoop& loop, double duration, SessionControl& control)
      : loop_(loop), duration_(duration), control_(control) {}
  // cpu < 0: not pinned; workers: the CPUs of the other threads (for the placement text).
  void run(int cpu, const std::vector<int>& workers);
  // Read after join.
  std::string placement = "not pinned";
  bool timer_slack = false;
  double runqueue_ms = -1;
  std::uint64_t involuntary_switches = 0;

 private:
  haptic::ServoLoop& loop_;
  double duration_;
  SessionControl& control_;
};

class LoggerWorker {
 public:
  LoggerWorker(haptic::ServoLoop& loop, const VisionWorker& vision, const ModelWorker& model,
               haptic::LatestValue<ViewStatus>& status, std::ostream* log, std::ostream* progress,
               double spin_time, SessionControl& control)
      : loop_(loop),
        vision_(vision),
        model_(model),
        status_slot_(status),
        log_(log),
        progress_(progress),
        spin_(spin_time),
        control_(control) {}
  void run();  // until the servo loop has ended and its ring is drained

  // A late (over 0.2 ms off its deadline) or missed (period over 2 ms) tick: [begin, end) s.
  struct Window {
    double begin, end;
    bool missed;
  };
  // Read after join.
  std::vector<Window> windows;
  std::uint64_t contact_ticks = 0, mode_switches = 0;
  bool have_mode = false;
  haptic::CollisionMode first_collision = haptic::CollisionMode::robust, last_collision = first_collision;
  haptic::ForceSource first_force = haptic::ForceSource::fem, last_force = first_force;

 private:
  void take(const haptic::HapticSample& x);
  void measure_rates(double t);
  haptic::ServoLoop& loop_;
  const VisionWorker& vision_;
  const ModelWorker& model_;
  haptic::LatestValue<ViewStatus>& status_slot_;
  std::ostream* log_;
  std::ostream* progress_;
  double spin_;
  SessionControl& control_;
  ViewStatus status_;
  double prev_start_ = -1, next_rate_ = 0.5, rate_t_ = 0;
  std::uint64_t rate_ticks_ = 0, rate_frames_ = 0, rate_solves_ = 0;
};

}  // namespace beatsim::session
