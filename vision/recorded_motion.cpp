#include "vision/recorded_motion.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace beatsim::vision {
namespace {

double sinc(double u) {
  if (std::abs(u) < 1e-12) return 1.0;
  const double x = std::numbers::pi * u;
  return std::sin(x) / x;
}

}  // namespace

RecordedMotion read_uestc_motion(const std::filesystem::path& csv, double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw std::invalid_argument(csv.string() + ": the sample rate must be positive (Hz)");
  std::ifstream in(csv);
  if (!in) throw std::invalid_argument(csv.string() + ": cannot read");
  const std::string header = "frame,poi_x,poi_y,poi_z";
  std::string line;
  std::getline(in, line);
  if (line.rfind(header, 0) != 0)
    throw std::invalid_argument(csv.string() + ": expected a header starting '" + header + "', got '" + line +
                                "'");
  std::vector<Eigen::Vector3d> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    std::stringstream ss(line);
    std::string cell;
    double v[4];
    for (double& x : v) {
      if (!std::getline(ss, cell, ','))
        throw std::invalid_argument(csv.string() + ": line " + std::to_string(n) + " is short");
      std::size_t used = 0;
      try {
        x = std::stod(cell, &used);
      } catch (const std::logic_error&) {
        used = 0;
      }
      if (used == 0 || !std::isfinite(x))
        throw std::invalid_argument(csv.string() + ": line " + std::to_string(n) + ": '" + cell +
                                    "' is not a finite number");
    }
    rows.emplace_back(v[1], v[2], v[3]);
  }
  if (rows.size() < 50)
    throw std::invalid_argument(csv.string() + ": " + std::to_string(rows.size()) +
                                " samples, need at least 50");
  RecordedMotion m;
  m.source = csv;
  m.rate_hz = rate_hz;
  m.position.resize(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) m.position.row(Eigen::Index(i)) = rows[i].transpose();
  return m;
}

std::filesystem::path uestc_motion_file(const std::string& which, const std::filesystem::path& data_dir) {
  const std::filesystem::path dir = data_dir / "heart_motion_3d_trajectories_uestc";
  if (which == "uestc-invivo") return dir / "measuresInvivo.csv";
  if (which == "uestc-phantom") return dir / "measuresPhantom.csv";
  return which;
}

Eigen::Vector3d interpolate(const RecordedMotion& motion, double t, int lobes) {
  const Eigen::Index n = motion.position.rows();
  if (n == 0) throw std::invalid_argument("interpolate: empty motion");
  if (lobes < 2) throw std::invalid_argument("interpolate: the Lanczos kernel needs at least 2 lobes");
  const double u = t * motion.rate_hz;
  const auto k0 = static_cast<long>(std::floor(u));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weights = 0;
  for (long k = k0 - lobes + 1; k <= k0 + lobes; ++k) {
    const double x = u - static_cast<double>(k);
    if (std::abs(x) >= lobes) continue;
    const double w = sinc(x) * sinc(x / lobes);
    const Eigen::Index i = std::clamp<Eigen::Index>(k, 0, n - 1);
    sum += w * motion.position.row(i).transpose();
    weights += w;
  }
  return sum / weights;
}

RecordedMotion resample(const RecordedMotion& motion, double rate_hz, int lobes) {
  if (!(rate_hz > 0)) throw std::invalid_argument("resample: the rate must be positive (Hz)");
  RecordedMotion out;
  out.source = motion.source;
  out.rate_hz = rate_hz;
  const auto n = static_cast<Eigen::Index>(std::floor(motion.duration() * rate_hz + 1e-9)) + 1;
  out.position.resize(n, 3);
  for (Eigen::Index k = 0; k < n; ++k)
    out.position.row(k) = interpolate(motion, static_cast<double>(k) / rate_hz, lobes).transpose();
  return out;
}

std::vector<double> sample_times(const RecordedMotion& motion) {
  std::vector<double> t(static_cast<std::size_t>(motion.position.rows()));
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<double>(k) / motion.rate_hz;
  return t;
}

}  // namespace beatsim::vision
