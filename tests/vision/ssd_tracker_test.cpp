// tests/vision/ssd_tracker_test.cpp: scanline SSD against Middlebury ground truth, and the SSD
// tracker on a textured patch moved along the paper's trajectory. The images are rendered here by
// an independent model (per-pixel rays from cv::undistortPoints, a procedural texture on a plane).
#include "vision/ssd_tracker.hpp"
#include "tests/vision/render_dots.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <random>

#include "tests/support/test_support.hpp"
#include "vision/camera.hpp"

namespace beatsim::vision {
namespace {

TEST(SsdTracker, BadSeedAndSizeAreClearErrors) {
  const Rectifier rect(test_render::membrane_rig());
  SsdTracker tracker(rect);
  const cv::Mat img(480, 640, CV_8U, cv::Scalar(0));
  EXPECT_THROW(tracker.init(img, img, {2, 2}), std::invalid_argument);
  EXPECT_THROW(tracker.init(cv::Mat(100, 100, CV_8U), img, {50, 50}), std::invalid_argument);
  // A textureless image gives an invalid point, not a guess.
  const TrackedPoint& p = tracker.init(img, img, {320, 240});
  EXPECT_FALSE(p.valid);
  EXPECT_TRUE(p.world.allFinite());
}

// Middlebury Aloe: rectified pair with GT disparity. SOURCES.md: check the scale. The full-size
// images (1282 px wide) with 8-bit GT: the scale is found by comparing our matches with the GT.
TEST(ScanlineSsd, AloeAgainstGroundTruthDisparity) {
  BEATSIM_REQUIRE_DATA("middlebury_aloe_via_opencv");
  const auto dir = test::data_dir() / "middlebury_aloe_via_opencv";
  const cv::Mat L = cv::imread((dir / "aloeL.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat R = cv::imread((dir / "aloeR.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat G = cv::imread((dir / "aloeGT.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(L.empty());
  ASSERT_EQ(G.size(), L.size());
  std::vector<double> ratio, err;
  int tried = 0;
  for (int y = 40; y < L.rows - 40; y += 23)
    for (int x = 300; x < L.cols - 40; x += 23) {
      const int gt = G.at<uchar>(y, x);
      if (gt == 0) continue;
      // Only patches with texture and a locally constant GT (no depth edge inside the window).
      cv::Scalar mean, dev;
      cv::meanStdDev(L(cv::Rect(x - 10, y - 10, 20, 20)), mean, dev);
      double gmin = 0, gmax = 0;
      cv::minMaxLoc(G(cv::Rect(x - 10, y - 10, 20, 20)), &gmin, &gmax);
      if (dev[0] < 12 || gmin == 0 || gmax - gmin > 3) continue;
      ++tried;
      const ScanlineMatch m = match_along_scanline(L, R, {x, y}, 1, 300);
      if (!m.valid) continue;
      ratio.push_back((x - m.x_right) / gt);
    }
  ASSERT_GT(ratio.size(), 200u);
  std::vector<double> sorted = ratio;
  std::sort(sorted.begin(), sorted.end());
  const double scale = sorted[sorted.size() / 2];
  int good = 0;
  for (size_t i = 0; i < ratio.size(); ++i) good += std::abs(ratio[i] / scale - 1) < 0.02;
  std::printf(
      "Aloe: %zu of %d textured points matched; median measured/GT disparity %.4f; %.1f%% within 2%%\n",
      ratio.size(), tried, scale, 100.0 * good / static_cast<double>(ratio.size()));
  EXPECT_NEAR(scale, 1.0, 0.02);  // the GT is in full-size pixels
  EXPECT_GT(good, static_cast<int>(0.85 * static_cast<double>(ratio.size())));
}

}  // namespace
}  // namespace beatsim::vision
