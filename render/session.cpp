// render/session.cpp
#include "render/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "render/vtk_io.hpp"

namespace beatsim::render {
namespace fs = std::filesystem;

const std::string& session_csv_header() {
  static const std::string h =
      "t_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,proxy_x_mm,proxy_y_mm,proxy_z_mm,force_x_N,force_y_N,force_z_"
      "N,"
      "contact";
  return h;
}

SessionRecorder::SessionRecorder(const fs::path& dir, const Surface& surface,
                                 const std::map<std::string, std::string>& meta, Samples samples)
    : dir_(dir), surface_(surface), last_t_(-std::numeric_limits<double>::infinity()) {
  fs::create_directories(dir_);
  if (samples == Samples::own) {
    csv_.open(dir_ / "session.csv");
    if (!csv_) throw std::runtime_error((dir_ / "session.csv").string() + ": cannot write");
    csv_ << session_csv_header() << "\n" << std::setprecision(10);
  }
  std::ofstream m(dir_ / "meta.txt");
  for (const auto& [k, v] : meta) {
    if (k.find(':') != std::string::npos || k.find('\n') != std::string::npos ||
        v.find('\n') != std::string::npos)
      throw std::invalid_argument("session meta key '" + k + "': no ':' in keys, no newlines");
    m << k << ": " << v << "\n";
  }
  surfaces_ = std::make_unique<PvdSeries>(dir_ / "surface.pvd");
}

SessionRecorder::~SessionRecorder() {
  try {
    close();
  } catch (...) {  // destructors must not throw; call close() to see errors
  }
}

void SessionRecorder::add_sample(const SessionSample& s) {
  if (!csv_.is_open())
    throw std::logic_error((dir_ / "session.csv").string() +
                           ": the samples of this session have another writer");
  if (!std::isfinite(s.t) || !s.stylus.allFinite() || !s.proxy.allFinite() || !s.force.allFinite())
    throw std::invalid_argument((dir_ / "session.csv").string() + ": sample at t = " + std::to_string(s.t) +
                                " is not finite");
  if (!(s.t > last_t_))
    throw std::invalid_argument((dir_ / "session.csv").string() + ": sample time " + std::to_string(s.t) +
                                " is not after " + std::to_string(last_t_));
  last_t_ = s.t;
  csv_ << s.t;
  for (const Eigen::Vector3d* v : {&s.stylus, &s.proxy, &s.force})
    for (int k = 0; k < 3; ++k) csv_ << ',' << (*v)(k);
  csv_ << ',' << (s.contact ? 1 : 0) << '\n';
}

void SessionRecorder::add_surface(double t, const Eigen::MatrixX3d& positions,
                                  const Eigen::VectorXd& von_mises) {
  char name[40];
  std::snprintf(name, sizeof name, "surface/frame_%06d.vtp", surface_frames_);
  std::vector<Field> f{{"displacement", positions - surface_.vertices, At::points}};
  if (von_mises.size() > 0) f.push_back({"von_mises", von_mises, At::points});
  write_surface_vtp(dir_ / name, surface_, positions, f);
  surfaces_->add(t, name);
  ++surface_frames_;
  if (surface_frames_ % 30 == 0) surfaces_->flush();  // a crashed session still opens
}

void SessionRecorder::add_dots(double t, const Eigen::MatrixX3d& d, const std::vector<std::uint8_t>& valid) {
  if (!dots_) dots_ = std::make_unique<PvdSeries>(dir_ / "dots.pvd");
  char name[40];
  std::snprintf(name, sizeof name, "dots/frame_%06d.vtp", dot_frames_);
  write_points_vtp(dir_ / name, d, valid);
  dots_->add(t, name);
  ++dot_frames_;
}

void SessionRecorder::close() {
  if (csv_.is_open()) {
    csv_.close();
    if (csv_.fail()) throw std::runtime_error((dir_ / "session.csv").string() + ": write failed");
  }
  if (surfaces_) surfaces_->flush();
  if (dots_) dots_->flush();
}

SessionLog read_session_log(const fs::path& path) {
  // A session directory, or a per-tick CSV file itself (e.g. the haptic session's --log).
  const bool is_file = fs::is_regular_file(path);
  const fs::path dir = is_file ? (path.has_parent_path() ? path.parent_path() : fs::path(".")) : path;
  const fs::path file = is_file ? path : path / "session.csv";
  std::ifstream in(file);
  if (!in)
    throw std::invalid_argument(file.string() + ": no session log (is " + path.string() +
                                " a session directory?)");
  SessionLog log;
  log.dir = is_file ? path : dir;
  std::string line;
  if (!std::getline(in, line))
    throw std::invalid_argument(file.string() + ":1: empty file, expected a header");
  // Columns by name, so logs with more columns (haptic's depth_mm, requested_*, timing) read too.
  std::vector<std::string> names;
  {
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  }
  static const char* kWanted[11] = {"t_s",        "stylus_x_mm", "stylus_y_mm", "stylus_z_mm",
                                    "proxy_x_mm", "proxy_y_mm",  "proxy_z_mm",  "force_x_N",
                                    "force_y_N",  "force_z_N",   "contact"};
  int col[11];
  for (int k = 0; k < 11; ++k) {
    const auto it = std::find_if(names.begin(), names.end(), [&](const std::string& n) {
      return n == kWanted[k] || (k == 0 && n == "time_s");
    });
    if (it == names.end())
      throw std::invalid_argument(file.string() + ":1: the header has no column '" + kWanted[k] +
                                  "' (expected " + session_csv_header() + ")");
    col[k] = static_cast<int>(it - names.begin());
  }
  const size_t width = names.size();
  int lineno = 1;
  double last = -std::numeric_limits<double>::infinity();
  std::vector<double> row(width);
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    size_t n = 0;
    while (std::getline(ss, cell, ',')) {
      if (n >= width) {
        n = width + 1;  // too many columns
        break;
      }
      size_t used = 0;
      try {
        row[n] = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || !std::isfinite(row[n]))
        throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": column '" + names[n] +
                                    "' value '" + cell + "' is not a finite number");
      ++n;
    }
    if (n != width)
      throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": expected " +
                                  std::to_string(width) + " columns");
    double v[11];
    for (int k = 0; k < 11; ++k) v[k] = row[static_cast<size_t>(col[k])];
    if (!(v[0] > last))
      throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": time " +
                                  std::to_string(v[0]) + " is not after the previous row");
    if (v[10] != 0 && v[10] != 1)
      throw std::invalid_argument(file.string() + ":" + std::to_string(lineno) + ": contact must be 0 or 1");
    last = v[0];
    log.samples.push_back({v[0], {v[1], v[2], v[3]}, {v[4], v[5], v[6]}, {v[7], v[8], v[9]}, v[10] == 1});
  }
  if (log.samples.empty()) throw std::invalid_argument(file.string() + ": the session has no samples");
  std::ifstream meta;
  if (!is_file) meta.open(dir / "meta.txt");  // a bare CSV has no meta
  for (int n = 1; meta.is_open() && std::getline(meta, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos)
      throw std::invalid_argument((dir / "meta.txt").string() + ":" + std::to_string(n) +
                                  ": expected 'key: value'");
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(' '));
    log.meta[line.substr(0, colon)] = value;
  }
  return log;
}

SessionMetrics session_metrics(const SessionLog& log, double limit) {
  if (!(limit > 0)) throw std::invalid_argument("session metrics: the safe force limit must be > 0 N");
  SessionMetrics m;
  const auto& s = log.samples;
  m.samples = static_cast<int>(s.size());
  if (s.empty()) return m;
  m.duration_s = s.back().t - s.front().t;
  double contact_force_time = 0;
  bool above_before = false;
  for (size_t i = 0; i < s.size(); ++i) {
    const double f = s[i].force.norm();
    if (f > m.peak_force_N) {
      m.peak_force_N = f;
      m.peak_time_s = s[i].t;
    }
    const bool above = f > limit;
    if (above && !above_before) ++m.limit_crossings;
    above_before = above;
    if (i + 1 < s.size()) {
      const double dt = s[i + 1].t - s[i].t;
      if (above) m.time_above_limit_s += dt;
      if (s[i].contact) {
        m.contact_time_s += dt;
        contact_force_time += f * dt;
      }
      m.path_length_mm += (s[i + 1].stylus - s[i].stylus).norm();
    }
  }
  m.mean_contact_force_N = m.contact_time_s > 0 ? contact_force_time / m.contact_time_s : 0;
  return m;
}

std::size_t frame_at(const std::vector<double>& times, double t) {
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  return it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin() - 1);
}

}  // namespace beatsim::render
