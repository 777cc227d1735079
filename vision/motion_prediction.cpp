#include "vision/motion_prediction.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace beatsim::vision {

MotionPredictor::MotionPredictor(MotionModelSettings settings) : s_(settings) {
  if (!(s_.heart_min_hz > 0 && s_.heart_max_hz > s_.heart_min_hz && s_.resp_min_hz > 0 &&
        s_.resp_max_hz > s_.resp_min_hz && s_.heart_harmonics >= 1 && s_.resp_harmonics >= 0 &&
        s_.window_s > 0 && s_.refit_period_s > 0))
    throw std::invalid_argument(
        "motion prediction: frequency bands must be positive and ordered, "
        "harmonics and window positive");
}

int MotionPredictor::basis_size() const { return 1 + 2 * s_.heart_harmonics + 2 * s_.resp_harmonics; }

void MotionPredictor::basis(double t, double heart_hz, double resp_hz, double* row) const {
  int k = 0;
  row[k++] = 1.0;
  // Harmonics by the angle-addition recurrence: two trigonometric calls per source, not 2H.
  auto series = [&](double w, int harmonics) {
    const double c1 = std::cos(w), s1 = std::sin(w);
    double c = c1, sn = s1;
    for (int h = 1; h <= harmonics; ++h) {
      row[k++] = c;
      row[k++] = sn;
      const double next_c = c * c1 - sn * s1;
      sn = sn * c1 + c * s1;
      c = next_c;
    }
  };
  series(2 * std::numbers::pi * heart_hz * t, s_.heart_harmonics);
  series(2 * std::numbers::pi * resp_hz * t, s_.resp_harmonics);
}

// Least squares over the window; returns the residual sum of squares (all three axes).
double MotionPredictor::fit(double heart_hz, double resp_hz, Eigen::MatrixX3d* coefficients) const {
  const int m = basis_size();
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(m, m);
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(m, 3);
  Eigen::VectorXd row(m);
  double yy = 0;
  for (const Sample& s : window_) {
    basis(s.t, heart_hz, resp_hz, row.data());
    normal.selfadjointView<Eigen::Lower>().rankUpdate(row);
    rhs += row * s.p.transpose();
    yy += s.p.squaredNorm();
  }
  normal.triangularView<Eigen::Upper>() = normal.transpose();
  // A whisper of ridge keeps the fit defined when a window is shorter than a respiration cycle.
  normal.diagonal().array() += 1e-9 * normal.trace() / m + 1e-12;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
  const Eigen::MatrixX3d c = ldlt.solve(rhs);
  if (coefficients) *coefficients = c;
  // RSS = y'y - 2 c'X'y + c'X'X c = y'y - c'X'y for the exact normal-equation solution.
  return yy - (c.array() * rhs.array()).sum();
}

void MotionPredictor::search_frequencies() {
  // Heartbeat first (respiration at its current guess, or its band centre), then respiration with
  // the heartbeat fixed, then a fine pass on the heartbeat: a coordinate search of the residual.
  auto best_of = [&](double lo, double hi, double step, auto&& rss_of) {
    double best = lo, best_rss = std::numeric_limits<double>::infinity();
    for (double f = lo; f <= hi + 1e-12; f += step) {
      const double r = rss_of(f);
      if (r < best_rss) best_rss = r, best = f;
    }
    return best;
  };
  double resp = resp_hz_ > 0 ? resp_hz_ : 0.5 * (s_.resp_min_hz + s_.resp_max_hz);
  double heart =
      best_of(s_.heart_min_hz, s_.heart_max_hz, 0.01, [&](double f) { return fit(f, resp, nullptr); });
  // A sub-harmonic with its harmonics can fit as well as the true fundamental: prefer the double
  // frequency when it explains the motion nearly as well.
  if (2 * heart <= s_.heart_max_hz && fit(2 * heart, resp, nullptr) <= 1.02 * fit(heart, resp, nullptr))
    heart *= 2;
  if (s_.resp_harmonics > 0)
    resp = best_of(s_.resp_min_hz, s_.resp_max_hz, 0.01, [&](double f) { return fit(heart, f, nullptr); });
  heart = best_of(heart - 0.02, heart + 0.02, 0.001, [&](double f) { return fit(f, resp, nullptr); });
  if (s_.resp_harmonics > 0)
    resp = best_of(resp - 0.01, resp + 0.01, 0.001, [&](double f) { return fit(heart, f, nullptr); });
  heart_hz_ = heart;
  resp_hz_ = resp;
}

void MotionPredictor::observe(double t, const Eigen::Vector3d& position) {
  if (!std::isfinite(t) || !position.allFinite()) return;  // never let a bad sample into the fit
  if (!window_.empty() && t <= window_.back().t) return;
  window_.push_back({t, position});
  while (window_.size() > 2 && t - window_.front().t > s_.window_s) window_.pop_front();
  if (t - window_.front().t < s_.min_history_s) return;
  if (t - last_search_t_ >= s_.refit_period_s) {
    search_frequencies();
    last_search_t_ = t;
  }
  fit(heart_hz_, resp_hz_, &coefficients_);
  fitted_ = coefficients_.allFinite();
}

Eigen::Vector3d MotionPredictor::predict(double t) const {
  if (window_.empty()) return Eigen::Vector3d::Zero();
  if (!fitted_) return window_.back().p;
  Eigen::VectorXd row(basis_size());
  basis(t, heart_hz_, resp_hz_, row.data());
  return coefficients_.transpose() * row;
}

StabilisationReport evaluate_stabilisation(const std::vector<double>& times,
                                           const Eigen::MatrixX3d& positions, const std::vector<bool>& valid,
                                           double latency_s, double warmup_s,
                                           const MotionModelSettings& settings) {
  return evaluate_stabilisation(times, positions, valid, positions, latency_s, warmup_s, settings);
}

StabilisationReport evaluate_stabilisation(const std::vector<double>& times, const Eigen::MatrixX3d& observed,
                                           const std::vector<bool>& valid, const Eigen::MatrixX3d& positions,
                                           double latency_s, double warmup_s,
                                           const MotionModelSettings& settings) {
  const size_t n = times.size();
  if (positions.rows() != static_cast<Eigen::Index>(n) || observed.rows() != static_cast<Eigen::Index>(n) ||
      valid.size() != n)
    throw std::invalid_argument("evaluate_stabilisation: times, positions and valid differ in length");
  if (!(latency_s >= 0)) throw std::invalid_argument("evaluate_stabilisation: latency must be >= 0");
  MotionPredictor predictor(settings);
  StabilisationReport r;
  size_t fed = 0;
  Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
  std::vector<size_t> scored;
  double residual2 = 0, occluded2 = 0;
  for (size_t i = 0; i < n; ++i) {
    while (fed < n && times[fed] <= times[i] - latency_s + 1e-12) {
      if (valid[fed]) predictor.observe(times[fed], observed.row(fed).transpose());
      ++fed;
    }
    if (times[i] - times.front() < warmup_s) continue;
    const double e2 = (predictor.predict(times[i]).transpose() - positions.row(i)).squaredNorm();
    residual2 += e2;
    if (!valid[i]) occluded2 += e2, ++r.occluded;
    scored.push_back(i);
    mean += positions.row(i);
  }
  if (scored.empty()) throw std::invalid_argument("evaluate_stabilisation: no sample after the warm-up");
  mean /= static_cast<double>(scored.size());
  double raw2 = 0;
  for (size_t i : scored) raw2 += (positions.row(i) - mean).squaredNorm();
  r.evaluated = static_cast<int>(scored.size());
  r.raw_rms_mm = std::sqrt(raw2 / r.evaluated);
  r.residual_rms_mm = std::sqrt(residual2 / r.evaluated);
  r.ratio = r.raw_rms_mm / std::max(r.residual_rms_mm, 1e-12);
  r.occluded_rms_mm = r.occluded ? std::sqrt(occluded2 / r.occluded) : 0.0;
  r.heart_hz = predictor.heart_hz();
  r.respiration_hz = predictor.respiration_hz();
  return r;
}

}  // namespace beatsim::vision
