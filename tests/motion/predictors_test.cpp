// The predictors of vision/predictors.hpp and their scoring, on motion they do not model: the
// twin's beating heart (vision::BeatingMotion, the beating experiment's synthetic motion) and a
// pulsatile beat with a drifting rate; plus the Lanczos resampling and the UESTC reader.
#include "vision/predictors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>

#include "tests/support/test_support.hpp"
#include "vision/recorded_motion.hpp"
#include "vision/twin/heart.hpp"

namespace beatsim::vision {
namespace {

struct Sequence {
  std::vector<double> t;
  Eigen::MatrixX3d p;
};

// The beating experiment's target (the patch centre) under vision::BeatingMotion at 30 Hz, with
// Gaussian tracking noise.
Sequence twin_beating(double seconds, double noise_mm, unsigned seed) {
  const BeatingMotion beat;
  const HeartPatchShape shape{80, 60, 15};
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_mm > 0 ? noise_mm : 1e-300);
  Sequence s;
  const int n = static_cast<int>(seconds * 30);
  s.p.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    const HeartState st = beat.state(shape, t);
    const Eigen::Vector3d p = st.t + st.R * st.deformation(0, 0);
    s.t.push_back(t);
    s.p.row(i) = p.transpose() + Eigen::RowVector3d(noise(rng), noise(rng), noise(rng));
  }
  return s;
}

// A pulsatile beat (exp(k cos) has every harmonic) whose rate drifts by +-5 %, and respiration.
Sequence drifting_beat(double seconds, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.03);
  Sequence s;
  const int n = static_cast<int>(seconds * 30);
  s.p.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    const double phase =
        2 * std::numbers::pi * (1.2 * t + 0.6 * std::sin(2 * std::numbers::pi * 0.02 * t) / (2 * 0.02 * 20));
    const double beat = std::exp(1.5 * std::cos(phase)) / std::exp(1.5) * 6.0;
    const double breath = 8.0 * std::pow(0.5 * (1 - std::cos(2 * std::numbers::pi * 0.23 * t)), 1.5);
    s.t.push_back(t);
    s.p.row(i) << 0.4 * beat + 0.3 * breath + noise(rng), 0.8 * beat - 0.2 * breath + noise(rng),
        0.5 * beat + breath + noise(rng);
  }
  return s;
}

void print(const char* what, const PredictionComparison& c) {
  std::printf(
      "%s: motion %.3f mm RMS; %.0f ms ahead after %.0f s (%d samples): hold %.4f mm, linear %.4f mm, "
      "%s %.4f mm; residual_vs_hold %.3f (linear %.3f)\n",
      what, c.raw_rms_mm.value_or(NAN), 1000 * c.horizon_s, c.warmup_s, c.scored, c.hold_rms_mm.value_or(NAN),
      c.linear_rms_mm.value_or(NAN), c.predictor.c_str(), c.predictor_rms_mm.value_or(NAN),
      c.residual_vs_hold.value_or(NAN), c.linear_vs_hold.value_or(NAN));
}

TEST(Predictors, HoldAndLinearAreWhatTheySay) {
  HoldLastPredictor hold;
  LinearPredictor linear;
  EXPECT_TRUE(hold.predict(1.0).isZero());
  for (auto* p : std::initializer_list<Predictor*>{&hold, &linear}) {
    p->observe(0.0, {1, 2, 3});
    p->observe(0.1, {2, 2, 1});
    p->observe(0.05, {9, 9, 9});   // out of order: ignored
    p->observe(0.2, {NAN, 0, 0});  // not finite: ignored
  }
  EXPECT_TRUE(hold.predict(0.3).isApprox(Eigen::Vector3d(2, 2, 1)));
  EXPECT_TRUE(linear.predict(0.3).isApprox(Eigen::Vector3d(4, 2, -3)));
}

TEST(Predictors, TwinBeatingMotionFloor) {
  for (double noise : {0.0, 0.05}) {
    const Sequence s = twin_beating(20, noise, 1);
    const PredictionComparison c = compare_predictors(s.t, s.p, {}, s.p, 1.0 / 30, 10.0);
    print(noise > 0 ? "twin beating motion, 0.05 mm noise" : "twin beating motion, no noise", c);
    ASSERT_TRUE(c.residual_vs_hold.has_value());
    EXPECT_LE(*c.residual_vs_hold, 0.5);
    EXPECT_LT(*c.predictor_rms_mm, *c.linear_rms_mm);
    if (noise == 0) {
      EXPECT_LE(*c.residual_vs_hold, 0.2);
    }  // the goal, where the motion allows
  }
}

TEST(Predictors, PerAxisModelMeetsTheFloorToo) {
  const Sequence s = twin_beating(20, 0.05, 5);
  AutoregressiveSettings per_axis;
  per_axis.cross_axes = false;
  AutoregressivePredictor ar(per_axis);
  HoldLastPredictor hold;
  const PredictionScore a = score_predictor(ar, s.t, s.p, {}, s.p, 1.0 / 30, 10.0);
  const PredictionScore h = score_predictor(hold, s.t, s.p, {}, s.p, 1.0 / 30, 10.0);
  ASSERT_TRUE(a.residual_rms_mm && h.residual_rms_mm);
  EXPECT_EQ(a.scored, h.scored);
  EXPECT_LE(*a.residual_rms_mm, 0.5 * *h.residual_rms_mm);
  EXPECT_EQ(ar.coefficients()(1, 0), 0.0);  // no cross-axis terms: A_1 is diagonal
  EXPECT_NE(ar.coefficients()(0, 0), 0.0);
}

TEST(Predictors, DriftingPulsatileBeatFloor) {
  const Sequence s = drifting_beat(40, 2);
  const PredictionComparison c = compare_predictors(s.t, s.p, {}, s.p, 1.0 / 30, 10.0);
  print("drifting pulsatile beat, 0.03 mm noise", c);
  ASSERT_TRUE(c.residual_vs_hold.has_value());
  EXPECT_LE(*c.residual_vs_hold, 0.5);
}

TEST(Predictors, LatencyHorizonAndOcclusionAreBridged) {
  const Sequence s = twin_beating(20, 0.05, 3);
  // Three frames of latency: the predictor sees samples 100 ms old.
  const PredictionComparison c = compare_predictors(s.t, s.p, {}, s.p, 3.0 / 30, 10.0);
  print("twin beating motion, 100 ms ahead", c);
  EXPECT_LE(*c.residual_vs_hold, 0.5);
  // An instrument hides the target for 0.5 s: the model bridges it; holding would not.
  std::vector<std::uint8_t> valid(s.t.size(), 1);
  Eigen::MatrixX3d hidden_truth = Eigen::MatrixX3d::Constant(s.p.rows(), 3, NAN);
  for (std::size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] >= 14.0 && s.t[i] < 14.5)
      valid[i] = 0, hidden_truth.row(Eigen::Index(i)) = s.p.row(Eigen::Index(i));
  AutoregressivePredictor ar;
  HoldLastPredictor hold;
  const PredictionScore sa = score_predictor(ar, s.t, s.p, valid, hidden_truth, 1.0 / 30, 10.0);
  const PredictionScore sh = score_predictor(hold, s.t, s.p, valid, hidden_truth, 1.0 / 30, 10.0);
  ASSERT_EQ(sa.scored, 15);
  // Far ahead, or after a loss longer than the window, the model neither runs away nor stalls.
  EXPECT_TRUE(ar.predict(1e9).allFinite());
  ar.observe(1e6, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(ar.ready());
  EXPECT_TRUE(ar.predict(1e6 + 1.0 / 30).isApprox(Eigen::Vector3d(1, 2, 3)));
  std::printf("0.5 s occlusion: autoregressive %.3f mm, hold %.3f mm\n", *sa.residual_rms_mm,
              *sh.residual_rms_mm);
  EXPECT_LT(*sa.residual_rms_mm, 0.5 * *sh.residual_rms_mm);
}

TEST(Predictors, ScoreOverNothingIsNull) {
  const Sequence s = twin_beating(5, 0, 4);
  const PredictionComparison late = compare_predictors(s.t, s.p, {}, s.p, 1.0 / 30, 100.0);
  EXPECT_EQ(late.scored, 0);
  EXPECT_FALSE(late.hold_rms_mm.has_value());
  EXPECT_FALSE(late.predictor_rms_mm.has_value());
  EXPECT_FALSE(late.residual_vs_hold.has_value());
  EXPECT_FALSE(late.raw_rms_mm.has_value());
  // A still target: hold is exact, a ratio to it is undefined, not 0 or infinity.
  const Eigen::MatrixX3d still = Eigen::MatrixX3d::Ones(s.p.rows(), 3);
  const PredictionComparison c = compare_predictors(s.t, still, {}, still, 1.0 / 30, 1.0);
  ASSERT_TRUE(c.hold_rms_mm.has_value());
  EXPECT_EQ(*c.hold_rms_mm, 0.0);
  EXPECT_FALSE(c.residual_vs_hold.has_value());
  EXPECT_THROW(compare_predictors(s.t, s.p, {1, 0}, s.p, 1.0 / 30, 1.0), std::invalid_argument);
  EXPECT_THROW(compare_predictors(s.t, s.p, {}, s.p, -1.0, 1.0), std::invalid_argument);
  AutoregressiveSettings bad;
  bad.order = 0;
  EXPECT_THROW(AutoregressivePredictor{bad}, std::invalid_argument);
}

TEST(RecordedMotion, LanczosResamplingBeatsLinearInterpolationOnABandLimitedSignal) {
  RecordedMotion m;
  m.rate_hz = 25;
  m.position.resize(250, 3);
  auto f = [](double t) {
    return Eigen::Vector3d(std::sin(2 * std::numbers::pi * 1.3 * t), std::cos(2 * std::numbers::pi * 3.1 * t),
                           0.5 * std::sin(2 * std::numbers::pi * 0.25 * t + 1));
  };
  for (int k = 0; k < 250; ++k) m.position.row(k) = f(k / 25.0).transpose();
  const RecordedMotion r = resample(m, 30.0);
  EXPECT_EQ(r.position.rows(), 299);                                                 // 9.96 s at 30 Hz
  EXPECT_TRUE(interpolate(m, 2.0).isApprox(m.position.row(50).transpose(), 1e-12));  // through the samples
  double lanczos2 = 0, linear2 = 0;
  int n = 0;
  for (Eigen::Index k = 30; k < r.position.rows() - 30; ++k, ++n) {  // away from the ends
    const double t = static_cast<double>(k) / 30.0;
    lanczos2 += (r.position.row(k).transpose() - f(t)).squaredNorm();
    const double u = t * 25;
    const auto i = static_cast<Eigen::Index>(u);
    const Eigen::Vector3d lin = (1 - (u - i)) * m.position.row(i) + (u - i) * m.position.row(i + 1);
    linear2 += (lin - f(t)).squaredNorm();
  }
  std::printf("25 -> 30 Hz: Lanczos RMS %.2e, linear RMS %.2e\n", std::sqrt(lanczos2 / n),
              std::sqrt(linear2 / n));
  EXPECT_LT(lanczos2, 0.1 * linear2);
}

TEST(RecordedMotion, ReaderNamesTheFileAndTheProblem) {
  const auto dir = test::scratch_dir("uestc");
  auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir / name) << body;
    return dir / name;
  };
  std::string good = "frame,poi_x,poi_y,poi_z,ap1_x\n";
  for (int i = 1; i <= 60; ++i) good += std::to_string(i) + ",1,2," + std::to_string(40 + 0.1 * i) + ",0\n";
  const RecordedMotion m = read_uestc_motion(write("good.csv", good));
  EXPECT_EQ(m.position.rows(), 60);
  EXPECT_DOUBLE_EQ(m.position(59, 2), 46.0);
  EXPECT_DOUBLE_EQ(m.duration(), 59 / 25.0);
  auto message = [](const std::filesystem::path& f) {
    try {
      read_uestc_motion(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(write("header.csv", "t,x,y,z\n1,2,3,4\n")).find("header.csv: expected a header"),
            std::string::npos);
  EXPECT_NE(message(write("nan.csv", "frame,poi_x,poi_y,poi_z\n1,2,x,4\n")).find("nan.csv: line 2"),
            std::string::npos);
  EXPECT_NE(
      message(write("short.csv", "frame,poi_x,poi_y,poi_z\n1,2,3\n")).find("short.csv: line 2 is short"),
      std::string::npos);
  EXPECT_NE(message(write("few.csv", "frame,poi_x,poi_y,poi_z\n1,2,3,4\n")).find("need at least 50"),
            std::string::npos);
  EXPECT_NE(message(dir / "missing.csv").find("missing.csv: cannot read"), std::string::npos);
}

}  // namespace
}  // namespace beatsim::vision
