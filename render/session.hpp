// render/session.hpp
// A recorded training session, the contract between the haptic loop (writer) and the replay and
// report commands (readers). A session is a directory:
//   session.csv   one row per haptic sample (any rate, times strictly increasing):
//                 t_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,proxy_x_mm,proxy_y_mm,proxy_z_mm,
//                 force_x_N,force_y_N,force_z_N,contact      (contact: 0 or 1; force on the hand)
//   meta.txt      "key: value" lines (scene, safe_force_N, device, ...), optional
//   surface.pvd   .vtp series of the tissue surface (deformed positions, point arrays
//                 "displacement" (mm, 3) and optionally "von_mises" (MPa)), times in s
//   dots.pvd      optional .vtp series of tracked points with "valid"
// Readers throw std::invalid_argument naming the file, the line and the problem.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "render/boundary_surface.hpp"

namespace beatsim::render {

struct SessionSample {
  double t = 0;  // s
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();
  Eigen::Vector3d proxy = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N
  bool contact = false;
};

struct SessionLog {
  std::filesystem::path dir;
  std::vector<SessionSample> samples;
  std::map<std::string, std::string> meta;
};

// The session.csv header line (exactly), for writers in other modules.
const std::string& session_csv_header();

class PvdSeries;

// Writes a session directory as the session runs. Samples are buffered by the stream (no
// allocation per sample beyond it); surfaces become one .vtp each. close() (or the destructor)
// finishes the files.
class SessionRecorder {
 public:
  // samples: own writes session.csv from add_sample(); external leaves session.csv to another
  // writer (the haptic loop's 1 kHz per-tick log, which read_session_log reads), and add_sample()
  // then throws std::logic_error.
  enum class Samples { own, external };
  SessionRecorder(const std::filesystem::path& dir, const Surface& surface,
                  const std::map<std::string, std::string>& meta = {}, Samples samples = Samples::own);
  ~SessionRecorder();
  SessionRecorder(const SessionRecorder&) = delete;
  SessionRecorder& operator=(const SessionRecorder&) = delete;

  // Throws std::invalid_argument for non-finite values or a time not after the previous sample.
  void add_sample(const SessionSample& s);
  // positions: #V by 3 deformed surface (mm); von_mises: #V (MPa) or empty.
  void add_surface(double t, const Eigen::MatrixX3d& positions, const Eigen::VectorXd& von_mises = {});
  void add_dots(double t, const Eigen::MatrixX3d& dots, const std::vector<std::uint8_t>& valid);
  void close();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  Surface surface_;
  std::ofstream csv_;
  std::unique_ptr<PvdSeries> surfaces_, dots_;
  double last_t_;
  int surface_frames_ = 0, dot_frames_ = 0;
};

// Reads session.csv and meta.txt of a session directory, or a CSV file given directly. Columns
// are found by name (t_s or time_s, stylus_*, proxy_*, force_*, contact), so the haptic session's
// per-tick log (apps/session/runner.cpp, with depth_mm, requested_*, timing columns) reads as well.
SessionLog read_session_log(const std::filesystem::path& dir_or_csv);

struct SessionMetrics {
  int samples = 0;
  double duration_s = 0;
  double peak_force_N = 0;
  double peak_time_s = 0;
  double time_above_limit_s = 0;  // sample-and-hold: sample i counts for [t_i, t_i+1)
  int limit_crossings = 0;        // times |F| went from <= limit to > limit
  double contact_time_s = 0;
  double mean_contact_force_N = 0;
  double path_length_mm = 0;  // polyline length of the stylus path
};

// Metrics of a log against a safe force limit (N, > 0).
SessionMetrics session_metrics(const SessionLog& log, double safe_limit_N);

// The index of the last time <= t in a sorted list (0 when t is before the first).
std::size_t frame_at(const std::vector<double>& times, double t);

}  // namespace beatsim::render
