#include "apps/session/session.hpp"

#include <cmath>
#include <fstream>
#include <ostream>
#include <stdexcept>

namespace beatsim::session {

void print_summary(const SessionSummary& s, double fem_rate, std::ostream& out, std::ostream& err) {
  const auto& t = s.timing;
  out << "model refresh " << s.solve_ms_mean << " ms mean, " << s.solve_ms_max << " ms max; tracking "
      << s.track_ms_mean << " ms mean, " << s.track_ms_max << " ms max; " << s.frames << " frames ("
      << s.frames_invalid << " flagged, " << s.frames_skipped << " skipped), " << s.models_rejected
      << " models rejected\n";
  if (s.solve_ms_mean > 1e3 / fem_rate)
    err << "session: warning: model refreshes took " << s.solve_ms_mean << " ms on average, longer than the "
        << 1e3 / fem_rate << " ms FEM period; coarsen the mesh (--set mesh.edge_length=6) or use "
        << "fewer --contact-nodes; the watchdog holds the force at zero while the model is older than "
           "200 ms\n";
  out << "ticks_total " << t.ticks_total << ", ticks_late " << t.ticks_late << " (" << 100 * t.within_fraction
      << " % within +-0.2 ms), ticks_missed " << t.ticks_missed << ", compute p50 " << t.compute_us_p50
      << " us, p99.9 " << t.compute_us_p999 << " us, force max " << t.force_max_N << " N, " << s.solves
      << " solves (" << s.solve_ms_mean << " ms mean), " << t.scheduling << ", servo on " << s.servo_cpu
      << "\n";
  if (t.ticks_late > 0 || t.ticks_missed > 0) out << "late/missed: " << s.missed_reason << "\n";
}

namespace {

// A JSON string literal of v (quotes and backslashes escaped).
std::string json_string(const std::string& v) {
  std::string r = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') r += '\\';
    r += c;
  }
  return r + "\"";
}

// The servo loop's timing and force figures.
void write_servo_timing(std::ostream& out, const haptic::TimingStats& t) {
  out << "  \"ticks_total\": " << t.ticks_total << ",\n"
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
      << "  \"log_dropped\": " << t.log_dropped << ",\n";
}

// The collision/force modes and the vision and FEM pipeline's figures.
void write_pipeline_figures(std::ostream& out, const SessionSummary& s) {
  out << "  \"contact_ticks\": " << s.contact_ticks << ",\n"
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
      << "  \"solve_ms_max\": " << s.solve_ms_max << ",\n";
}

// The scheduling, devices, models and CPU-stall diagnosis; the last field.
void write_environment(std::ostream& out, const SessionSummary& s) {
  const haptic::TimingStats& t = s.timing;
  out << "  \"scheduling\": " << json_string(t.scheduling) << ",\n"
      << "  \"vision_fem_threads_fifo\": " << (s.worker_fifo ? "true" : "false") << ",\n"
      << "  \"memory_locked\": " << (s.memory_locked ? "true" : "false") << ",\n"
      << "  \"device\": " << json_string(s.device) << ",\n"
      << "  \"model\": " << json_string(s.model) << ",\n"
      << "  \"vision\": " << json_string(s.vision) << ",\n"
      << "  \"frames_skipped\": " << s.frames_skipped << ",\n"
      << "  \"track_ms_mean\": " << s.track_ms_mean << ",\n"
      << "  \"track_ms_max\": " << s.track_ms_max << ",\n"
      << "  \"servo_cpu\": " << json_string(s.servo_cpu) << ",\n"
      << "  \"timer_slack_1ns\": " << (s.timer_slack_1ns ? "true" : "false") << ",\n"
      << "  \"servo_runqueue_ms\": " << s.servo_runqueue_ms << ",\n"
      << "  \"servo_involuntary_switches\": " << s.servo_involuntary_switches << ",\n"
      << "  \"steal_fraction\": " << s.steal_fraction << ",\n"
      << "  \"probe_stalls\": " << s.probe_stalls << ",\n"
      << "  \"probe_stall_ms_max\": " << s.probe_stall_ms_max << ",\n"
      << "  \"probe_stalled_fraction\": " << s.probe_stalled_fraction << ",\n"
      << "  \"late_in_cpu_stall\": " << s.late_in_cpu_stall << ",\n"
      << "  \"missed_in_cpu_stall\": " << s.missed_in_cpu_stall << ",\n"
      << "  \"missed_note\": " << json_string(s.missed_reason);
}

}  // namespace

void write_summary_json(const SessionSummary& s, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot open the summary for writing");
  out.precision(10);
  out << "{\n";
  write_servo_timing(out, s.timing);
  write_pipeline_figures(out, s);
  write_environment(out, s);
  out << "\n}\n";
  if (!out.flush()) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace beatsim::session
