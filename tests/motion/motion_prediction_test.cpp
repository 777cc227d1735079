#include "vision/motion_prediction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace beatsim::vision {
namespace {

// Ground truth from a generator outside the predictor's model class: a pulsatile heartbeat
// (exp(k cos) has infinitely many harmonics) whose rate drifts slowly (heart-rate variability),
// respiration as a raised-cosine power, and sensor noise.
struct Heart {
  double rate_hz = 1.2, resp_hz = 0.25, noise_mm = 0.03;
  Eigen::Vector3d at(double t) const {
    const double phase =
        2 * std::numbers::pi * (rate_hz * t + 0.02 * std::sin(2 * std::numbers::pi * 0.05 * t));
    const double beat = std::exp(1.5 * std::cos(phase)) / std::exp(1.5) * 6.0;  // mm, pulsatile
    const double breath = 8.0 * std::pow(0.5 * (1 - std::cos(2 * std::numbers::pi * resp_hz * t)), 1.5);
    return {0.4 * beat + 0.3 * breath, 0.8 * beat - 0.2 * breath, 0.5 * beat + breath};
  }
};

struct Sequence {
  std::vector<double> t;
  Eigen::MatrixX3d p;
  std::vector<bool> valid;
};

Sequence sample(const Heart& h, double seconds, double fps, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, h.noise_mm);
  Sequence s;
  const int n = static_cast<int>(seconds * fps);
  s.p.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    s.t.push_back(i / fps);
    s.p.row(i) = h.at(i / fps).transpose() + Eigen::RowVector3d(noise(rng), noise(rng), noise(rng));
    s.valid.push_back(true);
  }
  return s;
}

TEST(MotionPrediction, FindsHeartbeatAndRespiration) {
  const Heart h;
  const Sequence s = sample(h, 20, 30, 1);
  MotionPredictor p;
  for (size_t i = 0; i < s.t.size(); ++i) p.observe(s.t[i], s.p.row(i).transpose());
  ASSERT_TRUE(p.ready());
  EXPECT_NEAR(p.heart_hz(), h.rate_hz, 0.03);
  EXPECT_NEAR(p.respiration_hz(), h.resp_hz, 0.02);
}

TEST(MotionPrediction, StabilisedFrameRemovesMostOfTheMotion) {
  const Sequence s = sample(Heart{}, 24, 30, 2);
  const StabilisationReport r = evaluate_stabilisation(s.t, s.p, s.valid, 1.0 / 30, 12.0);
  EXPECT_GT(r.raw_rms_mm, 2.0);
  EXPECT_GE(r.ratio, 5.0) << "raw " << r.raw_rms_mm << " residual " << r.residual_rms_mm;
}

TEST(MotionPrediction, BridgesAnOcclusion) {
  Sequence s = sample(Heart{}, 24, 30, 3);
  int hidden = 0;
  for (size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] > 16.0 && s.t[i] < 16.5) s.valid[i] = false, ++hidden;  // instrument over the target
  const StabilisationReport r = evaluate_stabilisation(s.t, s.p, s.valid, 1.0 / 30, 12.0);
  EXPECT_EQ(r.occluded, hidden);
  EXPECT_GE(hidden, 14);
  // Holding the last seen position over the gap would be off by the motion itself.
  EXPECT_LT(r.occluded_rms_mm, 0.3 * r.raw_rms_mm);
}

TEST(MotionPrediction, IgnoresNonFiniteAndOutOfOrderSamples) {
  MotionPredictor p;
  p.observe(0.0, {1, 2, 3});
  p.observe(0.1, {1, 2, 3});
  p.observe(0.2, {NAN, 0, 0});
  p.observe(0.05, {9, 9, 9});
  EXPECT_TRUE(p.predict(0.2).isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(MotionPrediction, RejectsBadSettings) {
  MotionModelSettings bad;
  bad.heart_max_hz = 0.1;
  EXPECT_THROW(MotionPredictor{bad}, std::invalid_argument);
  EXPECT_THROW(evaluate_stabilisation({0.0}, Eigen::MatrixX3d(2, 3), {true}, 0.0, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::vision
