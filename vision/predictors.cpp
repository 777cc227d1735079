#include "vision/predictors.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace beatsim::vision {

void HoldLastPredictor::observe(double t, const Eigen::Vector3d& position) {
  if (!std::isfinite(t) || !position.allFinite() || (seen_ && t <= t_)) return;
  seen_ = true;
  t_ = t;
  p_ = position;
}

Eigen::Vector3d HoldLastPredictor::predict(double) const { return p_; }

void LinearPredictor::observe(double t, const Eigen::Vector3d& position) {
  if (!std::isfinite(t) || !position.allFinite() || (seen_ > 0 && t <= t1_)) return;
  t0_ = t1_, p0_ = p1_;
  t1_ = t, p1_ = position;
  seen_ = std::min(seen_ + 1, 2);
}

Eigen::Vector3d LinearPredictor::predict(double t) const {
  if (seen_ < 2) return p1_;
  return p1_ + (p1_ - p0_) * ((t - t1_) / (t1_ - t0_));
}

AutoregressivePredictor::AutoregressivePredictor(AutoregressiveSettings settings) : s_(settings) {
  if (!(s_.sample_period_s > 0 && s_.order >= 1 && s_.window_s > 0 && s_.min_history_s >= 0 &&
        s_.ridge >= 0 && s_.window_s >= 3 * s_.order * s_.sample_period_s))
    throw std::invalid_argument(
        "autoregressive predictor: the sample period, order and ridge must be positive and the window "
        "at least three orders long");
}

void AutoregressivePredictor::observe(double t, const Eigen::Vector3d& position) {
  if (!std::isfinite(t) || !position.allFinite()) return;
  if (grid_.empty()) {
    t0_ = t;
    last_index_ = 0;
    grid_.push_back({position, true});
    return;
  }
  const long k = std::lround((t - t0_) / s_.sample_period_s);
  if (k <= last_index_) return;
  const auto keep = static_cast<std::size_t>(std::lround(s_.window_s / s_.sample_period_s)) +
                    static_cast<std::size_t>(s_.order);
  if (static_cast<std::size_t>(k - last_index_) > keep) {  // lost for longer than a window: start afresh
    *this = AutoregressivePredictor(s_);
    observe(t, position);
    return;
  }
  // Bridge missed grid samples with the model (or the last sample before it is fitted).
  std::vector<Eigen::Vector3d> history;
  for (long gap = last_index_ + 1; gap < k; ++gap) {
    Eigen::Vector3d fill = grid_.back().p;
    if (fitted_ && static_cast<int>(grid_.size()) >= s_.order) {
      history.clear();
      for (auto it = grid_.end() - s_.order; it != grid_.end(); ++it) history.push_back(it->p);
      fill = step(history);
    }
    grid_.push_back({fill, false});
  }
  grid_.push_back({position, true});
  last_index_ = k;
  while (grid_.size() > keep) grid_.pop_front();
  if (static_cast<double>(grid_.size() - 1) * s_.sample_period_s >= s_.min_history_s) fit();
}

void AutoregressivePredictor::fit() {
  const int p = s_.order;
  const auto n = static_cast<int>(grid_.size());
  // Mean and range of the observed samples of the window.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  int real = 0;
  for (const Sample& s : grid_)
    if (s.real) sum += s.p, lo = lo.cwiseMin(s.p), hi = hi.cwiseMax(s.p), ++real;
  if (real == 0) return;
  const Eigen::Vector3d mean = sum / real;
  // Regression rows: every target whose p predecessors and itself were observed.
  std::vector<int> rows;
  for (int i = p; i < n; ++i) {
    bool ok = true;
    for (int j = i - p; j <= i && ok; ++j) ok = grid_[std::size_t(j)].real;
    if (ok) rows.push_back(i);
  }
  // At least two rows per unknown of a target.
  if (static_cast<int>(rows.size()) < 2 * (s_.cross_axes ? 3 * p : p)) return;
  // Regressor of target i: the p previous positions, newest first, minus the mean (3p).
  const int q = 3 * p;
  Eigen::VectorXd x(q);
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(q, q);
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(q, 3);
  for (int i : rows) {
    for (int j = 0; j < p; ++j) x.segment<3>(3 * j) = grid_[std::size_t(i - 1 - j)].p - mean;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(x);
    rhs += x * (grid_[std::size_t(i)].p - mean).transpose();
  }
  normal.triangularView<Eigen::Upper>() = normal.transpose();
  const double lift = s_.ridge * normal.trace() / q + 1e-12;
  Eigen::MatrixX3d a = Eigen::MatrixX3d::Zero(q, 3);
  if (s_.cross_axes) {
    normal.diagonal().array() += lift;
    a = normal.ldlt().solve(rhs);
  } else {
    for (int c = 0; c < 3; ++c) {  // the axis's own lags only: rows 3 j + c
      Eigen::MatrixXd own(p, p);
      Eigen::VectorXd b(p);
      for (int j = 0; j < p; ++j) {
        b(j) = rhs(3 * j + c, c);
        for (int k = 0; k < p; ++k) own(j, k) = normal(3 * j + c, 3 * k + c);
      }
      own.diagonal().array() += lift;
      const Eigen::VectorXd sol = own.ldlt().solve(b);
      for (int j = 0; j < p; ++j) a(3 * j + c, c) = sol(j);
    }
  }
  if (!a.allFinite()) return;
  a_ = a;
  mean_ = mean;
  // Multi-step predictions stay within the window's range widened by half of it: an unstable
  // fitted recursion must not run away while it bridges an occlusion.
  lo_ = lo - 0.5 * (hi - lo);
  hi_ = hi + 0.5 * (hi - lo);
  fitted_ = true;
}

Eigen::Vector3d AutoregressivePredictor::step(const std::vector<Eigen::Vector3d>& history) const {
  Eigen::Vector3d next = mean_;
  const auto h = static_cast<int>(history.size());
  for (int j = 0; j < s_.order; ++j)
    next += a_.middleRows<3>(3 * j).transpose() * (history[std::size_t(h - 1 - j)] - mean_);
  return next.cwiseMax(lo_).cwiseMin(hi_);
}

Eigen::Vector3d AutoregressivePredictor::predict(double t) const {
  if (grid_.empty()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d last = grid_.back().p;
  const double ahead =
      (t - (t0_ + static_cast<double>(last_index_) * s_.sample_period_s)) / s_.sample_period_s;
  if (!fitted_ || !(ahead > 0) || static_cast<int>(grid_.size()) < s_.order) return last;
  // Further ahead than the window is long, the model knows no more than the window's mean.
  if (ahead > static_cast<double>(grid_.size())) return mean_;
  const int steps = static_cast<int>(std::ceil(ahead - 1e-9));
  std::vector<Eigen::Vector3d> history;
  history.reserve(std::size_t(s_.order + steps));
  for (auto it = grid_.end() - s_.order; it != grid_.end(); ++it) history.push_back(it->p);
  Eigen::Vector3d prev = last;
  for (int i = 0; i < steps; ++i) {
    prev = history.back();
    history.push_back(step(history));
  }
  const double frac = ahead - (steps - 1);  // in (0, 1]
  return prev + frac * (history.back() - prev);
}

std::unique_ptr<Predictor> make_predictor(PredictorKind kind, double sample_period_s) {
  switch (kind) {
    case PredictorKind::hold:
      return std::make_unique<HoldLastPredictor>();
    case PredictorKind::linear:
      return std::make_unique<LinearPredictor>();
    case PredictorKind::autoregressive: {
      AutoregressiveSettings s;
      s.sample_period_s = sample_period_s;
      return std::make_unique<AutoregressivePredictor>(s);
    }
    case PredictorKind::fourier:
      return std::make_unique<FourierPredictor>();
  }
  throw std::invalid_argument("make_predictor: unknown predictor kind");
}

namespace {

void check_sequence(const std::vector<double>& times, const Eigen::MatrixX3d& observed,
                    const std::vector<std::uint8_t>& valid, const Eigen::MatrixX3d& truth, double horizon_s) {
  const auto n = static_cast<Eigen::Index>(times.size());
  if (observed.rows() != n || truth.rows() != n || (!valid.empty() && valid.size() != times.size()))
    throw std::invalid_argument("prediction scoring: times (" + std::to_string(n) + "), observed (" +
                                std::to_string(observed.rows()) + "), truth (" +
                                std::to_string(truth.rows()) + ") and valid (" +
                                std::to_string(valid.size()) + ") differ in length");
  if (!(horizon_s >= 0)) throw std::invalid_argument("prediction scoring: the horizon must be >= 0 s");
}

}  // namespace

PredictionScore score_predictor(Predictor& predictor, const std::vector<double>& times,
                                const Eigen::MatrixX3d& observed, const std::vector<std::uint8_t>& valid,
                                const Eigen::MatrixX3d& truth, double horizon_s, double warmup_s) {
  check_sequence(times, observed, valid, truth, horizon_s);
  PredictionScore score;
  double e2 = 0;
  std::size_t fed = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    for (; fed < times.size() && times[fed] <= times[i] - horizon_s + 1e-9; ++fed)
      if (valid.empty() || valid[fed])
        predictor.observe(times[fed], observed.row(Eigen::Index(fed)).transpose());
    const auto k = static_cast<Eigen::Index>(i);
    if (times[i] - times.front() < warmup_s || !truth.row(k).allFinite()) continue;
    e2 += (predictor.predict(times[i]) - truth.row(k).transpose()).squaredNorm();
    ++score.scored;
  }
  if (score.scored > 0) score.residual_rms_mm = std::sqrt(e2 / score.scored);
  return score;
}

PredictionComparison compare_predictors(const std::vector<double>& times, const Eigen::MatrixX3d& observed,
                                        const std::vector<std::uint8_t>& valid, const Eigen::MatrixX3d& truth,
                                        double horizon_s, double warmup_s, PredictorKind kind,
                                        double sample_period_s) {
  check_sequence(times, observed, valid, truth, horizon_s);
  PredictionComparison c;
  c.horizon_s = horizon_s;
  c.warmup_s = warmup_s;
  auto run = [&](PredictorKind k, std::string* name = nullptr) {
    const auto p = make_predictor(k, sample_period_s);
    if (name) *name = p->name();
    const PredictionScore s = score_predictor(*p, times, observed, valid, truth, horizon_s, warmup_s);
    c.scored = s.scored;
    return s.residual_rms_mm;
  };
  c.hold_rms_mm = run(PredictorKind::hold);
  c.linear_rms_mm = run(PredictorKind::linear);
  c.predictor_rms_mm = run(kind, &c.predictor);
  // The motion itself over the same samples.
  Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
  std::vector<Eigen::Index> scored;
  for (std::size_t i = 0; i < times.size(); ++i)
    if (times[i] - times.front() >= warmup_s && truth.row(Eigen::Index(i)).allFinite())
      scored.push_back(Eigen::Index(i)), mean += truth.row(Eigen::Index(i));
  if (!scored.empty()) {
    mean /= static_cast<double>(scored.size());
    double raw2 = 0;
    for (Eigen::Index i : scored) raw2 += (truth.row(i) - mean).squaredNorm();
    c.raw_rms_mm = std::sqrt(raw2 / static_cast<double>(scored.size()));
  }
  if (c.hold_rms_mm && *c.hold_rms_mm > 0) {
    if (c.predictor_rms_mm) c.residual_vs_hold = *c.predictor_rms_mm / *c.hold_rms_mm;
    if (c.linear_rms_mm) c.linear_vs_hold = *c.linear_rms_mm / *c.hold_rms_mm;
  }
  return c;
}

}  // namespace beatsim::vision
