// tests/vision/dots_cli_itest.cpp: `beatsim track dots` decides the polarity and says so, accepts
// --polarity and --dark, and a run that finds too few dots is exit 2 with a hint.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <random>

#include "tests/support/run_command.hpp"
#include "tests/support/test_support.hpp"
#include "tests/vision/render_dots.hpp"
#include "vision/rig.hpp"

namespace beatsim::vision {
namespace {

// The built-in membrane scene's 31 dots.
std::vector<Eigen::Vector2d> membrane_dots() {
  std::vector<Eigen::Vector2d> d;
  for (int j = 3; j >= -3; --j)
    for (int i = -2; i <= 2; ++i)
      if (std::hypot(15.0 * i, 10.0 * j) < 39) d.emplace_back(15.0 * i, 10.0 * j);
  return d;
}

// Three frames of dark dots on light (the independent renderer's bright dots, inverted).
std::string write_dark_frames(const std::filesystem::path& dir) {
  const StereoRig rig = test_render::membrane_rig();
  write_rig(rig, dir / "rig.yaml");
  std::mt19937 rng(9);
  for (int k = 0; k < 3; ++k) {
    const auto [l, r] =
        test_render::render_pair(rig, test_render::deformed(membrane_dots(), 1.0 * k), 1.5, 1.0, rng);
    cv::imwrite((dir / ("left_000" + std::to_string(k) + ".png")).string(), 255 - l);
    cv::imwrite((dir / ("right_000" + std::to_string(k) + ".png")).string(), 255 - r);
  }
  return " --rig '" + (dir / "rig.yaml").string() + "' --left '" + (dir / "left_%04d.png").string() +
         "' --right '" + (dir / "right_%04d.png").string() + "' -o '" + (dir / "t.csv").string() + "'";
}

int valid_rows(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  int valid = 0;
  while (std::getline(in, line)) valid += line.back() == '1';
  return valid;
}

TEST(DotsCli, AutoPolarityFindsDarkDotsAndSaysSo) {
  const auto dir = test::scratch_dir("dots_cli_auto");
  const std::string io = write_dark_frames(dir);
  auto res = test::run_beatsim("track dots" + io);
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_NE(res.out.find("polarity: dark (auto)"), std::string::npos) << res.out;
  EXPECT_EQ(valid_rows(dir / "t.csv"), 3 * 31);
  // --dark is --polarity dark.
  res = test::run_beatsim("track dots --dark" + io);
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_NE(res.out.find("polarity: dark"), std::string::npos) << res.out;
  EXPECT_EQ(valid_rows(dir / "t.csv"), 3 * 31);
}

TEST(DotsCli, TooFewDotsIsExitTwoWithAHint) {
  const auto dir = test::scratch_dir("dots_cli_few");
  const std::string io = write_dark_frames(dir);
  // The wrong polarity finds no dot: an error naming the input and what to try, not a CSV of zeros.
  auto res = test::run_beatsim("track dots --polarity bright" + io);
  EXPECT_EQ(res.exit_code, 2) << res.out;
  EXPECT_NE(res.err.find("left_%04d.png"), std::string::npos) << res.err;
  EXPECT_NE(res.err.find("0 of 31 dots"), std::string::npos) << res.err;
  EXPECT_NE(res.err.find("--polarity dark"), std::string::npos) << res.err;
  // Images without dots.
  const cv::Mat flat(480, 640, CV_8U, cv::Scalar(128));
  cv::imwrite((dir / "flat_0000.png").string(), flat);
  res = test::run_beatsim("track dots --rig '" + (dir / "rig.yaml").string() + "' --left '" +
                          (dir / "flat_%04d.png").string() + "' --right '" +
                          (dir / "flat_%04d.png").string() + "' -o '" + (dir / "f.csv").string() + "'");
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("flat_%04d.png"), std::string::npos) << res.err;
  // A polarity that does not exist.
  res = test::run_beatsim("track dots --polarity grey" + io);
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("--polarity"), std::string::npos) << res.err;
}

}  // namespace
}  // namespace beatsim::vision
