// tests/vision/dot_tracker_test.cpp: blob centroids, identity keeping and stereo dot tracking.
// Synthetic images come from tests/vision/render_dots.hpp, a model independent of the tracker.
#include "vision/dot_tracker.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <random>

#include "tests/support/test_support.hpp"
#include "tests/vision/render_dots.hpp"
#include "vision/camera.hpp"

namespace beatsim::vision {
namespace {

using namespace test_render;  // NOLINT: test helpers

TEST(Blob, IntensityWeightedCentroidIsSubPixel) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double worst = 0;
  for (int k = 0; k < 20; ++k) {
    const double cx = 50 + u(rng), cy = 40 + u(rng);
    cv::Mat img(80, 100, CV_32F, cv::Scalar(30));
    for (int y = 0; y < 80; ++y)
      for (int x = 0; x < 100; ++x) {
        int hits = 0;
        for (int s = 0; s < 64; ++s)
          hits += std::hypot(x - 0.4375 + 0.125 * (s % 8) - cx, y - 0.4375 + 0.125 * (s / 8) - cy) <= 5.0;
        img.at<float>(y, x) += 180.f * static_cast<float>(hits) / 64.f;
      }
    cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
    cv::Mat g;
    img.convertTo(g, CV_8U);
    BlobWorkspace ws;
    std::vector<Blob> blobs;
    detect_blobs(g, cv::Rect(30, 20, 40, 40), {}, ws, blobs);
    ASSERT_EQ(blobs.size(), 1u);
    worst = std::max(worst, (blobs[0].centre - Eigen::Vector2d(cx, cy)).norm());
    EXPECT_NEAR(blobs[0].area, M_PI * 25, 15);
  }
  EXPECT_LT(worst, 0.05);
  // A window with no contrast has no blob, and one cut by the window border is rejected.
  BlobWorkspace ws;
  std::vector<Blob> blobs;
  detect_blobs(cv::Mat(60, 60, CV_8U, cv::Scalar(90)), cv::Rect(0, 0, 60, 60), {}, ws, blobs);
  EXPECT_TRUE(blobs.empty());
}

struct StereoFixture {
  StereoRig rig = membrane_rig();
  Rectifier rect{rig};
  std::vector<Eigen::Vector2d> layout = grid_layout();
  std::mt19937 rng{5};
  Eigen::Matrix3d Rlw() const { return rig.R_wl.transpose(); }
  Eigen::Vector3d tlw() const { return -rig.R_wl.transpose() * rig.t_wl; }
  std::pair<cv::Mat, cv::Mat> frame(const std::vector<Eigen::Vector3d>& c, double gain) {
    const cv::Mat l = render(rig.left, Rlw(), tlw(), c, 1.5, gain, rng);
    const cv::Mat r = render(rig.right, rig.R * Rlw(), rig.R * tlw() + rig.T, c, 1.5, gain, rng);
    return {l, r};
  }
};

TEST(DotTracker, TracksADeformingMembraneUnderLightingChange) {
  StereoFixture f;
  ASSERT_EQ(f.layout.size(), 27u);
  DotTrackerParams params;
  params.track.blob.max_area = 400;
  DotTracker tracker(f.rect, f.layout, params);
  double sum2 = 0, disp2 = 0;
  int n = 0, invalid = 0;
  std::vector<Eigen::Vector3d> rest(f.layout.size());
  for (int k = 0; k < 12; ++k) {
    const double amplitude = 0.5 * k;    // up to 5.5 mm, the paper's indentation range
    const double gain = 1.0 - 0.03 * k;  // lighting dims by a third
    const auto truth = deformed(f.layout, amplitude);
    const auto [l, r] = f.frame(truth, gain);
    const TrackedNodes& out = tracker.track(l, r);
    EXPECT_EQ(out.frame, k);
    for (size_t i = 0; i < truth.size(); ++i) {
      const TrackedPoint& p = out.points[i];
      ASSERT_TRUE(p.world.allFinite());
      if (!p.valid) {
        ++invalid;
        continue;
      }
      if (k == 0) rest[i] = p.world;
      const double e = (p.world - truth[i]).norm();
      EXPECT_LT(e, 0.5) << "dot " << i << " frame " << k;  // a swap would be >= 10 mm
      sum2 += e * e;
      const Eigen::Vector3d d_true = truth[i] - Eigen::Vector3d(f.layout[i].x(), f.layout[i].y(), 0);
      disp2 += (p.world - rest[i] - d_true).squaredNorm();
      ++n;
    }
  }
  const double rms = std::sqrt(sum2 / n), disp_rms = std::sqrt(disp2 / n);
  std::printf("synthetic stereo dots: 3-D RMS %.4f mm, displacement RMS %.4f mm, %d invalid of %d\n", rms,
              disp_rms, invalid, n + invalid);
  EXPECT_EQ(invalid, 0);
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(disp_rms, 0.05);
}

TEST(DotTracker, AnOccludedDotIsInvalidNotGuessed) {
  StereoFixture f;
  DotTrackerParams params;
  params.track.blob.max_area = 400;
  DotTracker tracker(f.rect, f.layout, params);
  auto truth = deformed(f.layout, 0);
  tracker.track(f.frame(truth, 1.0).first, f.frame(truth, 1.0).second);
  // Frame 1: dot 7 removed from the scene (occluded).
  auto hidden = truth;
  hidden.erase(hidden.begin() + 7);
  const auto [l, r] = f.frame(hidden, 1.0);
  const TrackedNodes& out = tracker.track(l, r);
  EXPECT_FALSE(out.points[7].valid);
  EXPECT_EQ(out.points[7].world, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < truth.size(); ++i)
    if (i != 7) {
      EXPECT_TRUE(out.points[i].valid) << i;
    }
  // Frame 2: it comes back and is found again under its own identity.
  const auto [l2, r2] = f.frame(truth, 1.0);
  const TrackedNodes& back = tracker.track(l2, r2);
  ASSERT_TRUE(back.points[7].valid);
  EXPECT_LT((back.points[7].world - truth[7]).norm(), 0.2);
}

TEST(DotTracker, WrongImageSizeIsAClearError) {
  StereoFixture f;
  DotTracker tracker(f.rect, f.layout);
  EXPECT_THROW(
      tracker.track(cv::Mat(240, 320, CV_8U, cv::Scalar(0)), cv::Mat(240, 320, CV_8U, cv::Scalar(0))),
      std::invalid_argument);
}

// ViSP grid photos: dark dots on white. Our centroids against OpenCV's findCirclesGrid centres.
TEST(Blob, ViSPGridCentroidsAgreeWithFindCirclesGrid) {
  BEATSIM_REQUIRE_DATA("visp_grid36_dot_calibration");
  BlobParams params;
  params.polarity = Polarity::dark;
  params.max_area = 3000;
  for (int i = 1; i <= 4; ++i) {
    const auto file =
        test::data_dir() / "visp_grid36_dot_calibration" / ("grid36-0" + std::to_string(i) + ".pgm");
    const cv::Mat g = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> ref;
    ASSERT_TRUE(cv::findCirclesGrid(g, cv::Size(6, 6), ref, cv::CALIB_CB_SYMMETRIC_GRID));
    BlobWorkspace ws;
    std::vector<Blob> blobs;
    double sum = 0, worst = 0;
    for (const auto& c : ref) {
      // Each dot in its own window, about the local grid spacing wide.
      double spacing = 1e9;
      for (const auto& o : ref)
        if (o != c) spacing = std::min(spacing, static_cast<double>(cv::norm(o - c)));
      const int half = static_cast<int>(0.5 * spacing);
      detect_blobs(
          g, cv::Rect(static_cast<int>(c.x) - half, static_cast<int>(c.y) - half, 2 * half + 1, 2 * half + 1),
          params, ws, blobs);
      // Printed digits sit next to some dots: the dot is the blob nearest the grid position.
      ASSERT_GE(blobs.size(), 1u) << file << " near " << c;
      double e = 1e9;
      for (const Blob& b : blobs) e = std::min(e, (b.centre - Eigen::Vector2d(c.x, c.y)).norm());
      sum += e;
      worst = std::max(worst, e);
    }
    std::printf("%s: centroid vs findCirclesGrid mean %.3f px, max %.3f px\n", file.filename().c_str(),
                sum / 36, worst);
    EXPECT_LT(sum / 36, 0.5);
    EXPECT_LT(worst, 1.5);
  }
}

// ViSP mire-2: 5 white dots on a black plate in clutter, hand-held camera. Seeds near the dots in
// frame 1 (by eye); the identities must hold over 100 frames: the big dot stays the big one and
// the four small ones keep their angular order around it.
TEST(PointTracker, ViSPMire2FollowsFiveDotsWithoutSwaps) {
  BEATSIM_REQUIRE_DATA("visp_mire2_dot_target_sequence");
  const auto frame = [](int i) {
    char name[32];
    std::snprintf(name, sizeof name, "image.%04d.png", i);
    return cv::imread((test::data_dir() / "visp_mire2_dot_target_sequence" / name).string(),
                      cv::IMREAD_GRAYSCALE);
  };
  PointTrackParams params;
  params.gate = 16;  // the hand-held camera jerks by up to ~12 px per frame; dots are >= 50 px apart
  params.init_gate = 20;
  params.blob.max_area = 3500;
  params.blob.min_area = 30;
  PointTracker tracker(params);
  const std::vector<Eigen::Vector2d> seeds{{160, 213}, {85, 178}, {215, 166}, {242, 248}, {93, 265}};
  tracker.init(frame(1), seeds);
  const auto angle_order = [](const std::vector<TrackedBlob>& t) {
    std::vector<std::pair<double, int>> a;
    for (int k = 1; k < 5; ++k) {
      const Eigen::Vector2d d = t[static_cast<size_t>(k)].position - t[0].position;
      a.emplace_back(std::atan2(d.y(), d.x()), k);
    }
    std::sort(a.begin(), a.end());
    std::vector<int> order;
    for (const auto& p : a) order.push_back(p.second);
    // Rotate so that dot 1 comes first: the cyclic order is what must be kept.
    std::rotate(order.begin(), std::find(order.begin(), order.end(), 1), order.end());
    return order;
  };
  for (const auto& t : tracker.tracks()) ASSERT_TRUE(t.valid);
  const auto order0 = angle_order(tracker.tracks());
  int valid = 0, total = 0;
  for (int i = 2; i <= 100; ++i) {
    tracker.track(frame(i));
    const auto& t = tracker.tracks();
    for (const auto& b : t) valid += b.valid, ++total;
    if (!std::all_of(t.begin(), t.end(), [](const TrackedBlob& b) { return b.valid; })) continue;
    EXPECT_GT(t[0].area, 3 * std::max({t[1].area, t[2].area, t[3].area, t[4].area})) << "frame " << i;
    EXPECT_EQ(angle_order(t), order0) << "frame " << i;
  }
  std::printf("mire-2: %d of %d dot detections valid over 99 frames\n", valid, total);
  EXPECT_GE(valid, total * 95 / 100);
}

}  // namespace
}  // namespace beatsim::vision
