#include "haptic/session.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <thread>

#include "haptic/latest_value.hpp"
#include "haptic/safety.hpp"

namespace beatsim::haptic {
namespace {

struct TrackedFrame {
  double time = 0;
  bool valid = false;
  std::uint64_t sequence = 0;
};

// The vision and model threads run SCHED_FIFO below the servo loop when real time is asked for, so
// other load on the machine does not starve them into the watchdog. Returns whether it worked.
bool set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

void sleep_until(double epoch, double t) {
  const double now = monotonic_seconds() - epoch;
  if (t > now) std::this_thread::sleep_for(std::chrono::duration<double>(t - now));
}

void write_csv_header(std::ostream& out) {
  out << "time_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,proxy_x_mm,proxy_y_mm,proxy_z_mm,contact,depth_mm,"
         "force_x_N,force_y_N,force_z_N,requested_x_N,requested_y_N,requested_z_N,model_age_s,"
         "model_sequence,watchdog,lateness_us,compute_us\n";
}

void write_csv_row(std::ostream& out, const HapticSample& s) {
  char line[512];
  const int n = std::snprintf(
      line, sizeof line,
      "%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.6f,%llu,%d,%.1f,%.2f\n",
      s.time, s.stylus.x(), s.stylus.y(), s.stylus.z(), s.proxy.x(), s.proxy.y(), s.proxy.z(),
      s.contact ? 1 : 0, s.depth, s.force.x(), s.force.y(), s.force.z(), s.requested.x(), s.requested.y(),
      s.requested.z(), std::isfinite(s.model_age) ? s.model_age : -1.0,
      static_cast<unsigned long long>(s.model_sequence), s.watchdog ? 1 : 0, s.lateness_us, s.compute_us);
  out.write(line, n);
}

}  // namespace

Trajectory press_cycle(double x0, double y0) {
  return [x0, y0](double t) {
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
    return Eigen::Vector3d(x, y0, z);
  };
}

SessionSummary run_session(Device& device, ModelStage& model, const SessionConfig& cfg,
                           std::ostream* progress) {
  if (!(cfg.duration > 0 && cfg.duration <= 24 * 3600))
    throw std::invalid_argument("--duration " + std::to_string(cfg.duration) + ": must lie in (0, 86400] s");
  if (!(cfg.camera_rate >= 1 && cfg.camera_rate <= 1000) || !(cfg.fem_rate >= 1 && cfg.fem_rate <= 1000))
    throw std::invalid_argument("session: camera and FEM rates must lie in [1, 1000] Hz");
  std::ofstream log;
  if (!cfg.log.empty()) {
    log.open(cfg.log);
    if (!log) throw std::runtime_error(cfg.log.string() + ": cannot open the log for writing");
    write_csv_header(log);
  }
  SessionSummary summary;
  summary.device = device.name();
  summary.model = model.name();
  summary.vision = "stand-in: frames stamped at the camera rate, boundary motion scripted";

  ServoConfig servo = cfg.servo;
  servo.epoch = monotonic_seconds();
  const double epoch = servo.epoch;
  // Every buffer of the slot is sized by a first solve before the loop starts.
  ContactModel first;
  model.refresh(0, ContactFeedback{}, 1, first);
  ModelGate gate;
  if (!gate.admit(true, first)) throw std::runtime_error("session: the first model is not valid");
  LatestValue<ContactModel> models(first);
  models.publish(first);
  LatestValue<ContactFeedback> feedback;
  LatestValue<TrackedFrame> frames;

  device.open();
  HapticPipeline pipeline(device.limits(), cfg.pipeline, 1 / servo.rate);
  ServoLoop loop(device, pipeline, models, servo, &feedback);
  std::atomic<bool> stop{false};

  // Page faults stall a real-time thread: lock the process in memory when permitted.
  summary.memory_locked = servo.realtime && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  std::atomic<int> fifo_threads{0};
  std::thread vision([&] {
    if (servo.realtime && set_fifo(std::max(1, servo.priority - 30))) ++fifo_threads;
    for (std::uint64_t k = 1; !stop; ++k) {
      const double t = static_cast<double>(k) / cfg.camera_rate;
      sleep_until(epoch, t);
      if (stop) break;
      TrackedFrame f;
      f.time = t;
      f.sequence = k;
      f.valid = !(t >= cfg.dropout_start && t < cfg.dropout_start + cfg.dropout_length);
      frames.publish(f);
      ++summary.frames;
      if (!f.valid) ++summary.frames_invalid;
    }
  });
  double solve_sum = 0;
  std::atomic<std::uint64_t> solves{0};
  std::thread fem([&] {
    if (servo.realtime && set_fifo(std::max(1, servo.priority - 40))) ++fifo_threads;
    std::uint64_t seq = 2;
    for (std::uint64_t k = 1; !stop; ++k) {
      sleep_until(epoch, (static_cast<double>(k) + 0.5) / cfg.fem_rate);  // between frames
      if (stop) break;
      if (!frames.take()) continue;  // no new frame: nothing to solve
      const TrackedFrame f = frames.current();
      feedback.take();
      const double t0 = monotonic_seconds();
      ContactModel& back = models.back();
      if (f.valid) model.refresh(f.time, feedback.current(), seq, back);
      if (gate.admit(f.valid, back)) {  // an invalid frame leaves the last good model in force
        models.publish();
        ++seq;
      }
      const double ms = (monotonic_seconds() - t0) * 1e3;
      solves.fetch_add(1, std::memory_order_relaxed);
      solve_sum += ms;
      summary.solve_ms_max = std::max(summary.solve_ms_max, ms);
    }
  });
  std::atomic<bool> loop_done{false};
  std::thread haptic([&] {
    loop.run(cfg.duration, &stop);
    loop_done = true;
  });
  std::uint64_t contact_ticks = 0;
  auto drain = [&] {
    loop.log().drain([&](const HapticSample& s) {
      contact_ticks += s.contact ? 1 : 0;
      if (log) write_csv_row(log, s);
    });
  };
  // The main thread is the logger and reports progress.
  double next_report = 1;
  while (!loop_done) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    drain();
    const double t = monotonic_seconds() - epoch;
    if (progress && t >= next_report) {
      *progress << "session: " << static_cast<int>(t) << " / " << cfg.duration << " s, " << loop.ticks()
                << " ticks, " << solves.load() << " solves\n";
      next_report += 1;
    }
    if (t > cfg.duration + 5) break;  // the loop stopped early; do not wait forever
  }
  haptic.join();
  stop = true;
  vision.join();
  fem.join();
  drain();
  device.close();
  if (summary.memory_locked) munlockall();
  summary.worker_fifo = fifo_threads.load() == 2;
  summary.timing = loop.stats();
  summary.duration = cfg.duration;
  summary.models_rejected = gate.rejected();
  summary.solves = solves.load();
  summary.solve_ms_mean = summary.solves ? solve_sum / static_cast<double>(summary.solves) : 0;
  summary.contact_ticks = contact_ticks;
  if (log && !log.flush()) throw std::runtime_error(cfg.log.string() + ": write failed");
  return summary;
}

void write_summary_json(const SessionSummary& s, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot open the summary for writing");
  const TimingStats& t = s.timing;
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
      << "  \"missed_note\": "
      << str(t.ticks_missed == 0 ? "no tick period over 2 ms"
                                 : "periods over 2 ms: the servo thread was descheduled (shared 2-core "
                                   "machine; see scheduling)")
      << "\n}\n";
  if (!out.flush()) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace beatsim::haptic
