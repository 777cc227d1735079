// tests/vision/ssd_surgt_itest.cpp: the SSD tracker on real endoscope video it was not made for
// (SurgT, side by side, unrectified; rectified with its own calibration). Forward over the 10 frames,
// then backward from where it ended: the forward-backward error, and the forward motion against
// OpenCV's pyramidal Lucas-Kanade (an independent tracker) on the same points. A tracker that does
// not move fails the second check, because the tissue moves by many pixels over the clip.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>

#include "tests/support/test_support.hpp"
#include "vision/rig_import.hpp"
#include "vision/ssd_tracker.hpp"

namespace beatsim::vision {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(SsdSurgT, ForwardBackwardAndAgainstPyramidalLucasKanade) {
  BEATSIM_REQUIRE_DATA("surgt_endoscope_stereo_sample");
  const auto data = test::data_dir() / "surgt_endoscope_stereo_sample";
  const StereoRig rig = import_m1d1_rig(data / "calibration.yaml", 1280, 1024);
  RectifyOptions surgt;  // the data set's own convention (its rectify.yaml)
  surgt.zero_disparity = true;
  const Rectifier rect(rig, surgt);
  std::vector<cv::Mat> left, right;
  cv::VideoCapture cap((data / "video.mp4").string());
  cv::Mat frame, gray;
  while (cap.read(frame)) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    left.push_back(gray(cv::Rect(0, 0, 1280, 1024)).clone());
    right.push_back(gray(cv::Rect(1280, 0, 1280, 1024)).clone());
  }
  ASSERT_EQ(left.size(), 10u);
  // Seeds: OpenCV's strongest corners in the middle of the first left image, 40 px apart.
  std::vector<cv::Point2f> corners;
  const cv::Rect centre(320, 256, 640, 512);
  cv::goodFeaturesToTrack(left[0](centre), corners, 30, 0.01, 40, cv::noArray(), 7);
  ASSERT_GE(corners.size(), 10u);
  std::vector<cv::Point2f> lk_pts;
  for (auto& c : corners)
    lk_pts.push_back(c + cv::Point2f(static_cast<float>(centre.x), static_cast<float>(centre.y)));
  // OpenCV's pyramidal LK, frame to frame (its own sub-pixel tracking), forward to the last frame.
  std::vector<cv::Point2f> lk = lk_pts, next;
  std::vector<uchar> lk_ok(lk.size(), 1), status;
  std::vector<float> err;
  for (size_t k = 1; k < left.size(); ++k) {
    cv::calcOpticalFlowPyrLK(left[k - 1], left[k], lk, next, status, err, cv::Size(21, 21), 3,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-3));
    for (size_t i = 0; i < lk.size(); ++i) lk_ok[i] = lk_ok[i] && status[i];
    lk = next;
  }
  std::vector<double> fb, vs_lk, motion;
  int stereo_valid = 0, stereo_total = 0;
  for (size_t i = 0; i < lk_pts.size(); ++i) {
    const Eigen::Vector2d seed(lk_pts[i].x, lk_pts[i].y);
    SsdTracker fwd(rect);
    bool ok = true;
    for (size_t k = 0; k < left.size(); ++k) {
      const TrackedPoint& p = k == 0 ? fwd.init(left[k], right[k], seed) : fwd.track(left[k], right[k]);
      stereo_valid += p.valid;
      ++stereo_total;
    }
    const Eigen::Vector2d end = fwd.position();
    SsdTracker back(rect);
    for (size_t k = left.size(); k-- > 0;)
      if (k == left.size() - 1)
        back.init(left[k], right[k], end);
      else
        back.track(left[k], right[k]);
    ok = ok && end.allFinite() && back.position().allFinite();
    ASSERT_TRUE(ok);
    fb.push_back((back.position() - seed).norm());
    if (lk_ok[i]) {
      const Eigen::Vector2d lk_end(lk[i].x, lk[i].y);
      vs_lk.push_back((end - lk_end).norm());
      motion.push_back((lk_end - seed).norm());
    }
  }
  ASSERT_GE(vs_lk.size(), 10u);
  double fb_mean = 0;
  for (double e : fb) fb_mean += e;
  fb_mean /= static_cast<double>(fb.size());
  std::printf(
      "SSD on SurgT (%zu points, 10 frames): forward-backward error mean %.3f px, median %.3f px, worst %.3f "
      "px; "
      "forward end vs pyramidal LK: median %.3f px, worst %.3f px; LK motion median %.2f px; "
      "stereo valid %d of %d\n",
      fb.size(), fb_mean, median(fb), *std::max_element(fb.begin(), fb.end()), median(vs_lk),
      *std::max_element(vs_lk.begin(), vs_lk.end()), median(motion), stereo_valid, stereo_total);
  EXPECT_GT(median(motion), 2.0) << "the clip must move for the comparison to mean anything";
  EXPECT_LE(fb_mean, 0.5);
  EXPECT_LE(median(vs_lk), 0.5);
  EXPECT_GE(stereo_valid, stereo_total * 8 / 10);
}

}  // namespace
}  // namespace beatsim::vision
