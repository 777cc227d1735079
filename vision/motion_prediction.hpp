// vision/motion_prediction.hpp
// Predicting a tracked point on the beating heart, as the paper's conclusion asks ("as the surgeon
// works on a motion-free image, the target surface remains mobile, requiring that the robot correct
// automatically"). The motion is modelled as two quasi-periodic sources, heartbeat and respiration,
// each a truncated Fourier series whose fundamental is re-estimated online:
//   p(t) = c + sum_h [a_h cos(2 pi h f_c t) + b_h sin(2 pi h f_c t)]
//            + sum_k [d_k cos(2 pi k f_r t) + e_k sin(2 pi k f_r t)]
// (the adaptive Fourier model of Riviere's WFLC and of Ginhoux et al., "Active filtering of
// physiological motion in robotized surgery using predictive control", IEEE TRO 2005). Coefficients
// come from a least-squares fit over a sliding window; f_c and f_r from a periodic 1-D search of the
// fit residual. Prediction evaluates the series ahead in time, which also bridges frames where the
// target is occluded.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <vector>

namespace beatsim::vision {

struct MotionModelSettings {
  double heart_min_hz = 0.6;  // search band of the heartbeat fundamental
  double heart_max_hz = 3.5;
  int heart_harmonics = 4;
  double resp_min_hz = 0.08;  // search band of respiration
  double resp_max_hz = 0.6;
  int resp_harmonics = 2;
  double window_s = 12.0;       // history the coefficients are fitted on
  double refit_period_s = 1.0;  // how often the fundamentals are searched again
  double min_history_s = 3.0;   // shorter history: predict the last observation
};

class MotionPredictor {
 public:
  explicit MotionPredictor(MotionModelSettings settings = {});

  // A valid observation at time t (s, increasing). Frames where the target is lost are simply not
  // observed; predict() bridges them.
  void observe(double t, const Eigen::Vector3d& position);

  // Predicted position at time t (usually ahead of the last observation). Before any observation
  // it returns zero; before min_history_s it returns the last observation.
  Eigen::Vector3d predict(double t) const;

  bool ready() const { return fitted_; }
  double heart_hz() const { return heart_hz_; }
  double respiration_hz() const { return resp_hz_; }

 private:
  struct Sample {
    double t;
    Eigen::Vector3d p;
  };
  int basis_size() const;
  void basis(double t, double heart_hz, double resp_hz, double* row) const;
  double fit(double heart_hz, double resp_hz, Eigen::MatrixX3d* coefficients) const;
  void search_frequencies();

  MotionModelSettings s_;
  std::deque<Sample> window_;
  Eigen::MatrixX3d coefficients_;
  double heart_hz_ = 0;
  double resp_hz_ = 0;
  double last_search_t_ = -1e300;
  bool fitted_ = false;
};

// How well prediction stabilises a recorded or tracked trajectory: for each sample, the predictor
// has seen only the valid samples at least `latency_s` older and predicts the sample's position.
struct StabilisationReport {
  double raw_rms_mm = 0;       // RMS distance of the point from its mean position
  double residual_rms_mm = 0;  // RMS of (true - predicted) over the evaluated samples
  double ratio = 0;            // raw / residual: how much motion the stabilised frame removes
  double occluded_rms_mm = 0;  // residual RMS over samples flagged invalid (bridged), 0 if none
  int evaluated = 0;
  int occluded = 0;
  double heart_hz = 0;
  double respiration_hz = 0;
};

// times: #S (s, increasing); positions: #S by 3 (mm); valid: #S (false = occluded, the true position
// is still known and scored). Samples before `warmup_s` are not scored.
StabilisationReport evaluate_stabilisation(const std::vector<double>& times,
                                           const Eigen::MatrixX3d& positions, const std::vector<bool>& valid,
                                           double latency_s, double warmup_s,
                                           const MotionModelSettings& settings = {});

// The same with the predictor fed from `observed` (e.g. tracked) and scored against `truth`
// (e.g. the twin's ground truth): the residual a stabilised robot would really see.
StabilisationReport evaluate_stabilisation(const std::vector<double>& times, const Eigen::MatrixX3d& observed,
                                           const std::vector<bool>& valid, const Eigen::MatrixX3d& truth,
                                           double latency_s, double warmup_s,
                                           const MotionModelSettings& settings = {});

}  // namespace beatsim::vision
