// Prediction on real recorded heart-surface motion (UESTC ST-LSTM data, SOURCES.md 9): 3-D points
// tracked in stereo-endoscopic video of a phantom and an in-vivo heart. The frame rate is not
// stated; 25 fps (PAL endoscope video) is assumed, so frequencies are nominal.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"
#include "vision/motion_prediction.hpp"
#include "vision/predictors.hpp"
#include "vision/recorded_motion.hpp"

namespace beatsim::vision {
namespace {

constexpr double kFps = 25.0;

Eigen::MatrixX3d read_poi(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Eigen::Vector3d> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    double v[4];
    for (double& x : v) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    rows.emplace_back(v[1], v[2], v[3]);
  }
  Eigen::MatrixX3d p(rows.size(), 3);
  for (size_t i = 0; i < rows.size(); ++i) p.row(i) = rows[i].transpose();
  return p;
}

// Residual RMS of holding the last sample seen `lag` frames ago: what no prediction gives.
double hold_rms(const Eigen::MatrixX3d& p, int lag, int from) {
  double e2 = 0;
  for (int i = from; i < p.rows(); ++i) e2 += (p.row(i) - p.row(i - lag)).squaredNorm();
  return std::sqrt(e2 / (p.rows() - from));
}

class RecordedHeart : public ::testing::TestWithParam<const char*> {};

TEST_P(RecordedHeart, PredictionBeatsHoldingTheLastSample) {
  BEATSIM_REQUIRE_DATA("heart_motion_3d_trajectories_uestc");
  const Eigen::MatrixX3d p = read_poi(test::data_dir() / "heart_motion_3d_trajectories_uestc" / GetParam());
  ASSERT_EQ(p.rows(), 750);
  std::vector<double> t;
  for (int i = 0; i < p.rows(); ++i) t.push_back(i / kFps);
  const std::vector<bool> valid(t.size(), true);
  const int lag = 3;  // 120 ms of vision + control latency
  const double warmup = 12.0;
  const StabilisationReport r = evaluate_stabilisation(t, p, valid, lag / kFps, warmup);
  const double hold = hold_rms(p, lag, static_cast<int>(warmup * kFps));
  std::printf(
      "%s: raw %.3f mm, predicted residual %.3f mm (ratio %.2f), hold-last %.3f mm, "
      "heart %.3f Hz, respiration %.3f Hz (at an assumed %.0f fps)\n",
      GetParam(), r.raw_rms_mm, r.residual_rms_mm, r.ratio, hold, r.heart_hz, r.respiration_hz, kFps);
  EXPECT_LT(r.residual_rms_mm, hold);
  EXPECT_GT(r.ratio, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Uestc, RecordedHeart,
                         ::testing::Values("measuresPhantom.csv", "measuresInvivo.csv"));

}  // namespace
}  // namespace beatsim::vision

namespace beatsim::vision {
namespace {

// The three predictors one camera frame ahead on the recordings resampled to 30 Hz (Lanczos,
// vision/recorded_motion.hpp), scored after a 10 s warm-up over the rest (about 20 s). The
// recording is its own truth: its tracking noise is in both the input and the score.
class RecordedPredictors : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(RecordedPredictors, AutoregressiveFloorAgainstHoldingTheLastSample) {
  BEATSIM_REQUIRE_DATA("heart_motion_3d_trajectories_uestc");
  const auto [which, floor] = GetParam();
  const RecordedMotion m = resample(read_uestc_motion(uestc_motion_file(which, test::data_dir())), 30.0);
  const std::vector<double> t = sample_times(m);
  const PredictionComparison c = compare_predictors(t, m.position, {}, m.position, 1.0 / 30, 10.0);
  const PredictionComparison f =
      compare_predictors(t, m.position, {}, m.position, 1.0 / 30, 10.0, PredictorKind::fourier);
  std::printf(
      "%s at 30 Hz (Lanczos from an assumed 25 fps): motion %.3f mm RMS; one frame ahead after %.0f s "
      "(%d samples): hold %.4f mm, linear %.4f mm, autoregressive %.4f mm, fourier %.4f mm; "
      "residual_vs_hold %.3f (floor %.2f, goal 0.2 %s), linear_vs_hold %.3f\n",
      which, c.raw_rms_mm.value_or(NAN), c.warmup_s, c.scored, c.hold_rms_mm.value_or(NAN),
      c.linear_rms_mm.value_or(NAN), c.predictor_rms_mm.value_or(NAN), f.predictor_rms_mm.value_or(NAN),
      c.residual_vs_hold.value_or(NAN), floor, c.residual_vs_hold.value_or(1) <= 0.2 ? "met" : "not met",
      c.linear_vs_hold.value_or(NAN));
  ASSERT_TRUE(c.residual_vs_hold.has_value());
  EXPECT_GT(c.scored, 500);
  EXPECT_LE(*c.residual_vs_hold, floor);
  EXPECT_LT(*c.predictor_rms_mm, *c.linear_rms_mm);
}

INSTANTIATE_TEST_SUITE_P(Uestc, RecordedPredictors,
                         ::testing::Values(std::pair<const char*, double>{"uestc-phantom", 0.5},
                                           std::pair<const char*, double>{"uestc-invivo", 0.95}));

}  // namespace
}  // namespace beatsim::vision
