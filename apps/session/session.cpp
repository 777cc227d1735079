#include "apps/session/session.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "apps/session/runner.hpp"

namespace beatsim::session {

haptic::Trajectory press_cycle(double x0, double y0, double z0) {
  return [x0, y0, z0](double t) {
    const double c = std::fmod(t, 4.0);
    double z = 8, x = x0;
    if (c < 1) {
      z = 8 - 12 * c;  // down to -4 mm
    } else if (c < 3) {
      z = -4;
      x = x0 + 5 * (1 - std::cos(std::numbers::pi * (c - 1)));  // out 10 mm along x and back
    } else {
      z = -4 + 12 * (c - 3);
    }
    return Eigen::Vector3d(x, y0, z0 + z);
  };
}

SessionSummary run_session(haptic::Device& device, ModelStage& model, const SessionConfig& cfg,
                           std::ostream* progress, FrameSource* frames) {
  if (!(cfg.duration > 0 && cfg.duration <= 24 * 3600))
    throw std::invalid_argument("--duration " + std::to_string(cfg.duration) + ": must lie in (0, 86400] s");
  SessionRunner runner(device, model, cfg, frames, progress);
  runner.start();
  return runner.wait();
}

void write_summary_json(const SessionSummary& s, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot open the summary for writing");
  const haptic::TimingStats& t = s.timing;
  auto str = [](const std::string& v) {
    std::string r = "\"";
    for (char c : v) {
      if (c == '"' || c == '\\') r += '\\';
      r += c;
    }
    return r + "\"";
  };
  out.precision(10);
  out << "{\n"
      << "  \"ticks_total\": " << t.ticks_total << ",\n"
      << "  \"ticks_late\": " << t.ticks_late << ",\n"
      << "  \"ticks_missed\": " << t.ticks_missed << ",\n"
      << "  \"compute_us_p50\": " << t.compute_us_p50 << ",\n"
      << "  \"compute_us_p99\": " << t.compute_us_p99 << ",\n"
      << "  \"compute_us_p999\": " << t.compute_us_p999 << ",\n"
      << "  \"compute_us_max\": " << t.compute_us_max << ",\n"
      << "  \"force_max_N\": " << t.force_max_N << ",\n"
      << "  \"within_0_2ms_fraction\": " << t.within_fraction << ",\n"
      << "  \"deadlines_skipped\": " << t.deadlines_skipped << ",\n"
      << "  \"lateness_us_p999\": " << t.lateness_us_p999 << ",\n"
      << "  \"lateness_us_max\": " << t.lateness_us_max << ",\n"
      << "  \"period_us_max\": " << t.period_us_max << ",\n"
      << "  \"model_refreshes\": " << t.model_refreshes << ",\n"
      << "  \"watchdog_trips\": " << t.watchdog_trips << ",\n"
      << "  \"nonfinite_forces\": " << t.nonfinite << ",\n"
      << "  \"log_dropped\": " << t.log_dropped << ",\n"
      << "  \"contact_ticks\": " << s.contact_ticks << ",\n"
      << "  \"collision\": \"" << s.collision_start << "\",\n"
      << "  \"force_source\": \"" << s.force_start << "\",\n"
      << "  \"collision_end\": \"" << s.collision_end << "\",\n"
      << "  \"force_source_end\": \"" << s.force_end << "\",\n"
      << "  \"mode_switches\": " << s.mode_switches << ",\n"
      << "  \"duration_s\": " << s.duration << ",\n"
      << "  \"frames\": " << s.frames << ",\n"
      << "  \"frames_invalid\": " << s.frames_invalid << ",\n"
      << "  \"solves\": " << s.solves << ",\n"
      << "  \"models_rejected\": " << s.models_rejected << ",\n"
      << "  \"solve_ms_mean\": " << s.solve_ms_mean << ",\n"
      << "  \"solve_ms_max\": " << s.solve_ms_max << ",\n"
      << "  \"scheduling\": " << str(t.scheduling) << ",\n"
      << "  \"vision_fem_threads_fifo\": " << (s.worker_fifo ? "true" : "false") << ",\n"
      << "  \"memory_locked\": " << (s.memory_locked ? "true" : "false") << ",\n"
      << "  \"device\": " << str(s.device) << ",\n"
      << "  \"model\": " << str(s.model) << ",\n"
      << "  \"vision\": " << str(s.vision) << ",\n"
      << "  \"frames_skipped\": " << s.frames_skipped << ",\n"
      << "  \"track_ms_mean\": " << s.track_ms_mean << ",\n"
      << "  \"track_ms_max\": " << s.track_ms_max << ",\n"
      << "  \"servo_cpu\": " << str(s.servo_cpu) << ",\n"
      << "  \"timer_slack_1ns\": " << (s.timer_slack_1ns ? "true" : "false") << ",\n"
      << "  \"servo_runqueue_ms\": " << s.servo_runqueue_ms << ",\n"
      << "  \"servo_involuntary_switches\": " << s.servo_involuntary_switches << ",\n"
      << "  \"steal_fraction\": " << s.steal_fraction << ",\n"
      << "  \"probe_stalls\": " << s.probe_stalls << ",\n"
      << "  \"probe_stall_ms_max\": " << s.probe_stall_ms_max << ",\n"
      << "  \"probe_stalled_fraction\": " << s.probe_stalled_fraction << ",\n"
      << "  \"late_in_cpu_stall\": " << s.late_in_cpu_stall << ",\n"
      << "  \"missed_in_cpu_stall\": " << s.missed_in_cpu_stall << ",\n"
      << "  \"missed_note\": " << str(s.missed_reason) << "\n}\n";
  if (!out.flush()) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace beatsim::session
