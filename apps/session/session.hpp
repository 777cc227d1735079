// apps/session/session.hpp
// The multirate runtime of `beatsim session`, headless: a vision thread at camera rate stamps
// tracked frames, a model thread at the FEM rate turns the newest frame and the newest haptic
// contact into a contact model, the servo loop renders it at 1 kHz, and a logger thread drains the
// per-tick ring to CSV. Values pass only through LatestValue slots and the SPSC ring.
//
// The vision stage is a FrameSource (apps/session/frame_source.hpp): a real tracker
// (apps/session/vision_stage.hpp), or the stamped stand-in when the model stage moves its boundary by a
// scripted motion. The threads themselves live in SessionRunner (apps/session/runner.hpp), with
// run_session (start + wait) beside it. This file holds what a session is configured by and reports.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

#include "apps/session/frame_source.hpp"
#include "apps/session/model_stage.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/device.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/servo_loop.hpp"

namespace beatsim::session {

struct SessionConfig {
  double duration = 10;       // s
  double camera_rate = 30;    // Hz
  double fem_rate = 30;       // Hz
  haptic::ServoConfig servo;  // rate = haptic rate
  haptic::PipelineConfig pipeline;
  std::filesystem::path log;  // per-tick CSV; empty: none
  double dropout_start = -1;  // s; frames in [start, start + length) are flagged invalid
  double dropout_length = 0;  // s
  bool pin_cpus = true;       // servo thread on the last CPU, the other threads on the rest (>= 2 CPUs)
  // An idle spinner (SCHED_IDLE, on the servo thread's CPU) that records when that CPU stopped
  // running it: a late tick during such a stall was not the loop's fault (hypervisor, kernel). It
  // also keeps the virtual CPU from halting between ticks. Uses only CPU time nothing else wants.
  bool stall_probe = true;
};

struct SessionSummary {
  haptic::TimingStats timing;
  double duration = 0;
  std::uint64_t frames = 0, frames_invalid = 0;
  std::uint64_t solves = 0, models_rejected = 0;
  double solve_ms_mean = 0, solve_ms_max = 0;
  std::uint64_t contact_ticks = 0;
  std::string device, model, vision;
  bool worker_fifo = false;          // vision and model threads got SCHED_FIFO (below the servo loop)
  bool memory_locked = false;        // mlockall succeeded
  std::uint64_t frames_skipped = 0;  // camera frames not tracked because tracking ran late
  double track_ms_mean = 0, track_ms_max = 0;
  // Where the servo thread ran and what stalled it (the reasons for late and missed ticks).
  std::string servo_cpu;          // "CPU 1 (pinned; vision/FEM/logger on 0)" or why not pinned
  bool timer_slack_1ns = false;   // prctl(PR_SET_TIMERSLACK, 1) succeeded
  double servo_runqueue_ms = -1;  // time the servo thread waited runnable for a CPU (schedstat)
  double steal_fraction = -1;     // hypervisor steal over the session, of all CPU time (/proc/stat)
  std::uint64_t servo_involuntary_switches = 0;  // preemptions of the servo thread
  // The idle spinner's view: stalls over 0.5 ms of the servo CPU, and how many late and missed
  // ticks fell into one (-1: no probe).
  std::int64_t probe_stalls = -1;
  double probe_stall_ms_max = 0;
  double probe_stalled_fraction = -1;  // of the session the spinner was off its CPU (the base rate)
  std::int64_t late_in_cpu_stall = -1, missed_in_cpu_stall = -1;
  std::string missed_reason;  // filled from the figures above
  // The run-time switches: the modes at start and at the end, and how many switches the loop made.
  std::string collision_start, force_start, collision_end, force_end;
  std::uint64_t mode_switches = 0;
};

// The summary's figures as `beatsim session` prints them: refresh and tracking times and frame
// counts, then the servo's ticks, to out; a warning when refreshes outran the FEM period, to err.
void print_summary(const SessionSummary& summary, double fem_rate, std::ostream& out, std::ostream& err);

// The summary as JSON (ticks_total, ticks_late, ticks_missed, compute_us_p50, compute_us_p999,
// force_max_N and the rest).
void write_summary_json(const SessionSummary& summary, const std::filesystem::path& file);

}  // namespace beatsim::session
