// tests/vision/dot_partial_test.cpp: dots that an instrument partly hides are flagged, never
// mislocated; the polarity is found from the images. Images from tests/vision/render_dots.hpp (a
// renderer independent of the tracker); the occluder is painted over them afterwards.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>

#include "tests/vision/render_dots.hpp"
#include "vision/camera.hpp"
#include "vision/dot_tracker.hpp"

namespace beatsim::vision {
namespace {

using namespace test_render;  // NOLINT: test helpers

struct Scene {
  StereoRig rig = membrane_rig();
  Rectifier rect{rig};
  std::vector<Eigen::Vector2d> layout = grid_layout();
  std::vector<Eigen::Vector3d> truth = deformed(layout, 1.0);
  std::mt19937 rng{11};
  // Bright dots on dark (the renderer's look), or inverted: dark dots on light.
  std::pair<cv::Mat, cv::Mat> frame(bool dark) {
    auto [l, r] = render_pair(rig, truth, 1.5, 1.0, rng);
    if (dark) l = 255 - l, r = 255 - r;
    return {l, r};
  }
  // Dot k in the original left image: centre and radius (px).
  std::pair<Eigen::Vector2d, double> left_dot(std::size_t k) const {
    const Eigen::Vector3d xl = world_to_left(rig, truth[k]);
    return {project(rig.left, xl), 1.5 * rig.left.K(0, 0) / xl.z()};
  }
};

// An instrument shaft over dot k from its right: it hides `cover` of the dot's diameter.
void occlude(cv::Mat& img, const Eigen::Vector2d& c, double r, double cover, int grey) {
  const int x0 = static_cast<int>(std::lround(c.x() + r - 2 * r * cover));
  cv::rectangle(img, cv::Point(x0, static_cast<int>(c.y() - 3 * r)),
                cv::Point(static_cast<int>(c.x() + 5 * r), static_cast<int>(c.y() + 3 * r)), cv::Scalar(grey),
                cv::FILLED);
}

// Tracks one clean frame, then one with dot k half hidden, for each polarity and occluder grey.
TEST(DotPartial, AHalfHiddenDotIsFlaggedAndNoDotIsMislocated) {
  const std::size_t k = 12;  // an inner dot
  for (bool dark : {false, true}) {
    for (int grey : {0, 40, 215, 255}) {
      for (double cover : {0.3, 0.6}) {
        Scene s;
        DotTracker tracker(s.rect, s.layout);
        auto [l0, r0] = s.frame(dark);
        tracker.track(l0, r0);
        ASSERT_EQ(tracker.polarity(), dark ? Polarity::dark : Polarity::bright);
        auto [l, r] = s.frame(dark);
        const auto [c, radius] = s.left_dot(k);
        occlude(l, c, radius, cover, grey);
        const TrackedNodes& out = tracker.track(l, r);
        for (std::size_t i = 0; i < s.truth.size(); ++i) {
          const TrackedPoint& p = out.points[i];
          if (i != k) {
            EXPECT_TRUE(p.valid) << "dot " << i;
          }
          if (p.valid) {
            EXPECT_LT((p.world - s.truth[i]).norm(), 0.2)
                << "dot " << i << " mislocated (dark " << dark << ", occluder " << grey << ", cover " << cover
                << ")";
          }
        }
        EXPECT_FALSE(out.points[k].valid)
            << "dark " << dark << ", occluder grey " << grey << ", cover " << cover;
      }
    }
  }
}

// Hidden in the right view only: the stereo match is flagged, the left track is kept.
TEST(DotPartial, HalfHiddenInTheRightViewOnlyIsFlagged) {
  const std::size_t k = 8;
  for (int grey : {40, 255}) {
    Scene s;
    DotTracker tracker(s.rect, s.layout);
    auto [l0, r0] = s.frame(false);
    tracker.track(l0, r0);
    auto [l, r] = s.frame(false);
    const Eigen::Vector3d xr = world_to_right(s.rig, s.truth[k]);
    occlude(r, project(s.rig.right, xr), 1.5 * s.rig.right.K(0, 0) / xr.z(), 0.5, grey);
    const TrackedNodes& out = tracker.track(l, r);
    EXPECT_FALSE(out.points[k].valid) << "occluder " << grey;
    // An occluder like the background leaves a half dot (flagged partial); a bright one merges
    // with the dot into a blob that is not the dot (lost). Neither is located.
    if (grey == 40) {
      EXPECT_EQ(tracker.status()[k], DotStatus::partial);
    }
    EXPECT_NE(tracker.status()[k], DotStatus::tracked) << "occluder " << grey;
    // Uncovered again, it is tracked at once under its own identity.
    auto [l2, r2] = s.frame(false);
    const TrackedPoint& back = tracker.track(l2, r2).points[k];
    ASSERT_TRUE(back.valid);
    EXPECT_LT((back.world - s.truth[k]).norm(), 0.2);
  }
}

// The check above can fail: with the partial-blob tests switched off the half-hidden dot is
// accepted and lands far from the truth.
TEST(DotPartial, WithoutTheWholeBlobTestsAHalfDotIsMislocated) {
  const std::size_t k = 12;
  Scene s;
  DotTrackerParams params;
  params.min_symmetry = 0;
  params.max_clutter = 1;
  params.partial_area_ratio = 0.01;
  DotTracker tracker(s.rect, s.layout, params);
  auto [l0, r0] = s.frame(false);
  tracker.track(l0, r0);
  auto [l, r] = s.frame(false);
  const auto [c, radius] = s.left_dot(k);
  occlude(l, c, radius, 0.5, 40);
  const TrackedPoint& p = tracker.track(l, r).points[k];
  ASSERT_TRUE(p.valid);
  EXPECT_GT((p.world - s.truth[k]).norm(), 0.3);
}

// The same on the very first frame, where the dot has no history yet: the other dots are the
// reference.
TEST(DotPartial, AHalfHiddenDotOnTheFirstFrameIsFlagged) {
  const std::size_t k = 20;
  for (bool dark : {false, true})
    for (int grey : {0, 40, 255}) {
      Scene s;
      DotTracker tracker(s.rect, s.layout);
      auto [l, r] = s.frame(dark);
      const auto [c, radius] = s.left_dot(k);
      occlude(l, c, radius, 0.5, grey);
      const TrackedNodes& out = tracker.track(l, r);
      EXPECT_FALSE(out.points[k].valid) << "dark " << dark << ", occluder " << grey;
      int valid = 0;
      for (std::size_t i = 0; i < s.truth.size(); ++i)
        if (out.points[i].valid) {
          ++valid;
          EXPECT_LT((out.points[i].world - s.truth[i]).norm(), 0.2) << "dot " << i;
        }
      EXPECT_EQ(valid, static_cast<int>(s.truth.size()) - 1);
    }
}

// The polarity vote on the layout's seeds, and an image with no dots at all.
TEST(DotPartial, PolarityIsChosenFromTheImages) {
  for (bool dark : {false, true}) {
    Scene s;
    DotTracker tracker(s.rect, s.layout);
    auto [l, r] = s.frame(dark);
    tracker.track(l, r);
    EXPECT_EQ(tracker.polarity(), dark ? Polarity::dark : Polarity::bright);
    const PolarityChoice& c = tracker.polarity_choice();
    const int n = 2 * static_cast<int>(s.layout.size());
    EXPECT_EQ(dark ? c.dark : c.bright, n);
    EXPECT_LT(dark ? c.bright : c.dark, n / 4);
  }
  Scene s;
  BlobWorkspace ws;
  const cv::Mat flat(480, 640, CV_8U, cv::Scalar(128));
  DotTracker probe(s.rect, s.layout);
  EXPECT_EQ(choose_polarity(flat, probe.seeds(), 30, 25, {}, ws).polarity, Polarity::automatic);
  std::vector<Blob> blobs;
  BlobParams bad;
  bad.polarity = Polarity::automatic;
  EXPECT_THROW(detect_blobs(flat, cv::Rect(0, 0, 50, 50), bad, ws, blobs), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::vision
