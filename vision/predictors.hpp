// vision/predictors.hpp
// Predictors of a tracked point's position under one interface, and their scoring: the baselines
// (hold the last sample; linear extrapolation of the last two) and an autoregressive model fitted
// online, beside the Fourier model of vision/motion_prediction.hpp (adapted to the interface).
//
// Autoregressive model (vector AR, on the camera's sample grid of period T):
//   x_n - m = sum_{i=1..p} A_i (x_{n-i} - m) + e_n,
// x the 3-D position, m the mean of the window, A_i 3 by 3 (diagonal with cross_axes off: one
// scalar AR per axis). The A_i are refitted at every observation by ridge-regularised least
// squares over the last window_s seconds (the covariance method of linear prediction on a sliding
// window: Makhoul, "Linear prediction: a tutorial review", Proc. IEEE 63(4), 1975). It needs no assumed rate
// or harmonic count, so it follows real rate variability; the cross-axis terms let one axis's beat predict
// another's (on the recorded in-vivo motion 0.79 of hold against 0.85 per axis, phantom 0.21 against 0.24).
// Predicting h samples ahead iterates the recursion h times (fractional steps interpolate); samples missed on
// the grid (occlusion) are bridged with the model's own prediction and never used in the fit.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vision/motion_prediction.hpp"

namespace beatsim::vision {

class Predictor {
 public:
  virtual ~Predictor() = default;
  // A valid observation at time t (s, increasing); non-finite or out-of-order samples are ignored.
  virtual void observe(double t, const Eigen::Vector3d& position) = 0;
  // Predicted position at time t (s), usually ahead of the last observation; zero before any.
  virtual Eigen::Vector3d predict(double t) const = 0;
  virtual std::string name() const = 0;
};

// No prediction: the last observation.
class HoldLastPredictor final : public Predictor {
 public:
  void observe(double t, const Eigen::Vector3d& position) override;
  Eigen::Vector3d predict(double t) const override;
  std::string name() const override { return "hold"; }

 private:
  bool seen_ = false;
  double t_ = 0;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
};

// The line through the last two observations (the last one alone until there are two).
class LinearPredictor final : public Predictor {
 public:
  void observe(double t, const Eigen::Vector3d& position) override;
  Eigen::Vector3d predict(double t) const override;
  std::string name() const override { return "linear"; }

 private:
  int seen_ = 0;
  double t0_ = 0, t1_ = 0;
  Eigen::Vector3d p0_ = Eigen::Vector3d::Zero(), p1_ = Eigen::Vector3d::Zero();
};

struct AutoregressiveSettings {
  double sample_period_s = 1.0 / 30;  // T: the camera frame; observations are snapped to this grid
  int order = 20;                     // p: 0.67 s at 30 Hz, about a heartbeat period
  double window_s = 16.0;             // history the coefficients are fitted on
  double min_history_s = 2.0;         // shorter history: hold the last observation
  double ridge = 1e-4;                // relative Tikhonov weight (of the mean diagonal)
  bool cross_axes = true;             // full 3 by 3 A_i (false: one AR per axis)
};

class AutoregressivePredictor final : public Predictor {
 public:
  explicit AutoregressivePredictor(AutoregressiveSettings settings = {});  // throws on bad settings
  void observe(double t, const Eigen::Vector3d& position) override;
  Eigen::Vector3d predict(double t) const override;
  std::string name() const override { return "autoregressive"; }
  bool ready() const { return fitted_; }
  // #3p by 3: row 3 i + b, column c is entry (c, b) of A_{i+1}.
  const Eigen::MatrixX3d& coefficients() const { return a_; }

 private:
  struct Sample {
    Eigen::Vector3d p;
    bool real;  // observed, not bridged
  };
  void fit();
  Eigen::Vector3d step(const std::vector<Eigen::Vector3d>& history) const;  // next sample after history

  AutoregressiveSettings s_;
  std::deque<Sample> grid_;  // the last samples on the grid, oldest first
  long last_index_ = 0;      // grid index of grid_.back()
  double t0_ = 0;            // time of grid index 0
  Eigen::MatrixX3d a_;
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero(), lo_, hi_;
  bool fitted_ = false;
};

// The Fourier model of vision/motion_prediction.hpp through this interface.
class FourierPredictor final : public Predictor {
 public:
  explicit FourierPredictor(MotionModelSettings settings = {}) : p_(settings) {}
  void observe(double t, const Eigen::Vector3d& position) override { p_.observe(t, position); }
  Eigen::Vector3d predict(double t) const override { return p_.predict(t); }
  std::string name() const override { return "fourier"; }

 private:
  MotionPredictor p_;
};

enum class PredictorKind { hold, linear, autoregressive, fourier };

// sample_period_s: the camera frame (the autoregressive model's grid).
std::unique_ptr<Predictor> make_predictor(PredictorKind kind, double sample_period_s);

// Residual RMS (mm) of `predictor` over a sequence: at each sample i with t_i - t_0 >= warmup_s
// and a finite truth row, the predictor has seen the valid observations at least horizon_s older
// (horizon = one camera frame plus any latency) and predicts t_i. Null when nothing is scored.
// times: #S (s, increasing); observed, truth: #S by 3 (mm); valid: #S flags (empty = all valid).
struct PredictionScore {
  std::optional<double> residual_rms_mm;
  int scored = 0;
};
PredictionScore score_predictor(Predictor& predictor, const std::vector<double>& times,
                                const Eigen::MatrixX3d& observed, const std::vector<std::uint8_t>& valid,
                                const Eigen::MatrixX3d& truth, double horizon_s, double warmup_s);

// Hold, linear and the predictor of `kind` on the same sequence, as score_predictor.
struct PredictionComparison {
  double horizon_s = 0, warmup_s = 0;
  int scored = 0;
  std::optional<double> raw_rms_mm;        // RMS distance of the truth from its mean (scored samples)
  std::optional<double> hold_rms_mm;       // hold the last sample
  std::optional<double> linear_rms_mm;     // linear extrapolation
  std::optional<double> predictor_rms_mm;  // the predictor of `kind`
  std::optional<double> residual_vs_hold;  // predictor_rms_mm / hold_rms_mm
  std::optional<double> linear_vs_hold;    // linear_rms_mm / hold_rms_mm
  std::string predictor;                   // its name
};
PredictionComparison compare_predictors(const std::vector<double>& times, const Eigen::MatrixX3d& observed,
                                        const std::vector<std::uint8_t>& valid, const Eigen::MatrixX3d& truth,
                                        double horizon_s, double warmup_s,
                                        PredictorKind kind = PredictorKind::autoregressive,
                                        double sample_period_s = 1.0 / 30);

}  // namespace beatsim::vision
