// Prediction on real recorded heart-surface motion (UESTC ST-LSTM data, SOURCES.md 9): 3-D points
// tracked in stereo-endoscopic video of a phantom and an in-vivo heart. The frame rate is not
// stated; 25 fps (PAL endoscope video) is assumed, so frequencies are nominal.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"
#include "vision/motion_prediction.hpp"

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
