// tests/vision/dot_visp_test.cpp: the polarity vote on real images of dot targets that beatsim did
// not make (ViSP, ../shared/data/SOURCES.md sets 6 and 7). What is known there: mire-2 shows white
// dots on a black plate, grid36 black dots on white paper; the grid's centres from OpenCV's
// findCirclesGrid. Skips loudly without the data.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_support.hpp"
#include "vision/blob.hpp"
#include "vision/point_tracker.hpp"

namespace beatsim::vision {
namespace {

cv::Mat mire(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "image.%04d.png", i);
  return cv::imread((test::data_dir() / "visp_mire2_dot_target_sequence" / name).string(),
                    cv::IMREAD_GRAYSCALE);
}

// Auto polarity on frame 1 (seeds near the dots, by eye), then the chosen polarity tracks the five
// dots through the 100 frames.
TEST(DotViSP, Mire2IsBrightAndTrackedWithTheChosenPolarity) {
  BEATSIM_REQUIRE_DATA("visp_mire2_dot_target_sequence");
  const std::vector<Eigen::Vector2d> seeds{{160, 213}, {85, 178}, {215, 166}, {242, 248}, {93, 265}};
  PointTrackParams params;
  params.gate = 16;
  params.init_gate = 20;
  params.blob.max_area = 3500;
  params.blob.min_area = 30;
  BlobWorkspace ws;
  const cv::Mat first = mire(1);
  ASSERT_FALSE(first.empty());
  const PolarityChoice c = choose_polarity(first, seeds, 45, params.init_gate, params.blob, ws);
  std::printf("mire-2 polarity vote: bright %d, dark %d of 5 seeds -> %s\n", c.bright, c.dark,
              polarity_name(c.polarity));
  ASSERT_EQ(c.polarity, Polarity::bright);
  EXPECT_EQ(c.bright, 5);
  params.blob.polarity = c.polarity;
  PointTracker tracker(params);
  tracker.init(first, seeds);
  int valid = 0, total = 0;
  for (int i = 2; i <= 100; ++i) {
    tracker.track(mire(i));
    for (const auto& t : tracker.tracks()) valid += t.valid, ++total;
  }
  std::printf("mire-2 with auto polarity: %d of %d detections valid\n", valid, total);
  EXPECT_GE(valid, total * 95 / 100);
}

// Auto polarity at OpenCV's grid centres, then our centroids under the chosen polarity agree with them.
TEST(DotViSP, Grid36IsDarkAndItsCentroidsAgreeWithFindCirclesGrid) {
  BEATSIM_REQUIRE_DATA("visp_grid36_dot_calibration");
  for (int i = 1; i <= 4; ++i) {
    const auto file =
        test::data_dir() / "visp_grid36_dot_calibration" / ("grid36-0" + std::to_string(i) + ".pgm");
    const cv::Mat g = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> ref;
    ASSERT_TRUE(cv::findCirclesGrid(g, cv::Size(6, 6), ref, cv::CALIB_CB_SYMMETRIC_GRID)) << file;
    // Each dot votes in its own window, about the local grid spacing wide (the grid is seen in
    // perspective, so spacings differ).
    BlobParams params;
    params.max_area = 3000;
    BlobWorkspace ws;
    std::vector<Eigen::Vector2d> seeds;
    std::vector<int> halves;
    int dark = 0, bright = 0;
    for (const auto& p : ref) {
      double spacing = 1e9;
      for (const auto& o : ref)
        if (o != p) spacing = std::min(spacing, static_cast<double>(cv::norm(o - p)));
      seeds.emplace_back(p.x, p.y);
      halves.push_back(static_cast<int>(0.5 * spacing));
      const PolarityChoice one = choose_polarity(g, {seeds.back()}, halves.back(), 0.3 * spacing, params, ws);
      dark += one.dark;
      bright += one.bright;
    }
    std::printf("%s polarity vote: dark %d, bright %d of 36\n", file.filename().c_str(), dark, bright);
    EXPECT_GE(dark, 34) << file;  // printed digits beside a few dots may make one ambiguous
    EXPECT_LE(bright, 2) << file;
    params.polarity = dark > bright ? Polarity::dark : Polarity::bright;
    std::vector<Blob> blobs;
    double worst = 0;
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      const Eigen::Vector2d& s = seeds[k];
      const int half = halves[k];
      detect_blobs(g,
                   cv::Rect(static_cast<int>(s.x()) - half, static_cast<int>(s.y()) - half, 2 * half + 1,
                            2 * half + 1),
                   params, ws, blobs);
      double e = 1e9;
      for (const Blob& b : blobs) e = std::min(e, (b.centre - s).norm());
      worst = std::max(worst, e);
    }
    EXPECT_LT(worst, 1.5) << file;
  }
}

}  // namespace
}  // namespace beatsim::vision
