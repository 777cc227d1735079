// tests/vision/ssd_itest.cpp: the SSD tracker on a textured patch moved along the paper's
// trajectory. The images are rendered here by
// an independent model (per-pixel rays from cv::undistortPoints, a procedural texture on a plane).
#include "tests/vision/render_dots.hpp"
#include "vision/ssd_tracker.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <random>

#include "tests/support/test_support.hpp"
#include "vision/camera.hpp"

namespace beatsim::vision {
namespace {

cv::Mat to_cv(const Eigen::MatrixXd& e) {  // OpenCV's own copy, not beatsim's
  cv::Mat m;
  cv::eigen2cv(e, m);
  return m;
}

// A foam-like texture: a sum of random plane waves (wavelengths 1.5-6 mm) in world x, y, tabulated
// once on a 0.04 mm grid over 100 x 100 mm and sampled bilinearly.
struct Texture {
  static constexpr double kStep = 0.04, kHalf = 50;
  cv::Mat table;
  explicit Texture(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ang(0, 2 * M_PI), len(1.5, 6.0);
    std::vector<Eigen::Vector3d> waves;
    for (int i = 0; i < 24; ++i) {
      const double a = ang(rng), k = 2 * M_PI / len(rng);
      waves.emplace_back(k * std::cos(a), k * std::sin(a), ang(rng));
    }
    const int n = static_cast<int>(2 * kHalf / kStep) + 1;
    table.create(n, n, CV_32F);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = -kHalf + j * kStep, y = -kHalf + i * kStep;
        double s = 0;
        for (const auto& w : waves) s += std::sin(w.x() * x + w.y() * y + w.z());
        table.at<float>(i, j) = static_cast<float>(128 + 90 * std::tanh(s / 3.5));
      }
  }
  double operator()(double x, double y) const {
    const double u = (x + kHalf) / kStep, v = (y + kHalf) / kStep;
    const int j = static_cast<int>(std::floor(u)), i = static_cast<int>(std::floor(v));
    if (i < 0 || j < 0 || i + 1 >= table.rows || j + 1 >= table.cols) return 128;
    const double a = u - j, b = v - i;
    const float* r0 = table.ptr<float>(i);
    const float* r1 = table.ptr<float>(i + 1);
    return (1 - b) * ((1 - a) * static_cast<double>(r0[j]) + a * static_cast<double>(r0[j + 1])) +
           b * ((1 - a) * static_cast<double>(r1[j]) + a * static_cast<double>(r1[j + 1]));
  }
};

// Per-pixel world rays of one camera (computed once: the rig does not move).
struct Rays {
  Eigen::Vector3d centre;
  std::vector<Eigen::Vector3d> dirs;  // 2x2 sub-samples per pixel
  Rays(const Camera& cam, const Eigen::Matrix3d& Rcw, const Eigen::Vector3d& tcw) {
    std::vector<cv::Point2d> sub, out;
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x)
        for (int s = 0; s < 4; ++s) sub.emplace_back(x - 0.25 + 0.5 * (s % 2), y - 0.25 + 0.5 * (s / 2));
    cv::undistortPoints(sub, out, to_cv(cam.K), to_cv(cam.D).reshape(1, 1), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-12));
    centre = -Rcw.transpose() * tcw;
    for (const auto& p : out) dirs.push_back(Rcw.transpose() * Eigen::Vector3d(p.x, p.y, 1));
  }
  // The textured plane z = offset.z(), shifted in x, y by offset.
  cv::Mat render(const Texture& tex, const Eigen::Vector3d& offset, std::mt19937& rng) const {
    cv::Mat img(480, 640, CV_8U);
    std::normal_distribution<double> noise(0, 1.5);
    for (int i = 0; i < 480 * 640; ++i) {
      double v = 0;
      for (int s = 0; s < 4; ++s) {
        const Eigen::Vector3d& d = dirs[static_cast<size_t>(4 * i + s)];
        const double lambda = (offset.z() - centre.z()) / d.z();
        const Eigen::Vector3d hit = centre + lambda * d;
        v += tex(hit.x() - offset.x(), hit.y() - offset.y());
      }
      img.data[i] = cv::saturate_cast<uchar>(v / 4 + noise(rng));
    }
    return img;
  }
};

// The paper's foam-heart trajectory x = 10 cos t, y = 10 sin t, z = 10 (cos t + sin t) (mm), one loop
// in 60 frames (about 50 mm/s at 30 Hz), minus its start so the patch starts at rest position.
Eigen::Vector3d trajectory(int k) {
  const double t = 2 * M_PI * k / 60.0;
  return Eigen::Vector3d(10 * std::cos(t), 10 * std::sin(t), 10 * (std::cos(t) + std::sin(t))) -
         Eigen::Vector3d(10, 0, 10);
}

TEST(SsdTracker, FollowsTheTrajectoryWithinFloor) {
  const StereoRig rig = test_render::membrane_rig();
  const Rectifier rect(rig);
  const Eigen::Matrix3d Rlw = rig.R_wl.transpose();
  const Eigen::Vector3d tlw = -Rlw * rig.t_wl;
  const Rays left(rig.left, Rlw, tlw), right(rig.right, rig.R * Rlw, rig.R * tlw + rig.T);
  const Texture tex(42);
  std::mt19937 rng(9);
  SsdTracker tracker(rect);
  const Eigen::Vector2d seed(300, 250);
  // The seed's world point on the plane at frame 0 (independent of the tracker: ray through OpenCV).
  std::vector<cv::Point2d> in{{seed.x(), seed.y()}}, out;
  cv::undistortPoints(in, out, to_cv(rig.left.K), to_cv(rig.left.D).reshape(1, 1), cv::noArray(),
                      cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-12));
  const Eigen::Vector3d dir = rig.R_wl * Eigen::Vector3d(out[0].x, out[0].y, 1);
  const Eigen::Vector3d X0 = rig.t_wl + (0 - rig.t_wl.z()) / dir.z() * dir;
  double sum2 = 0;
  int valid = 0;
  for (int k = 0; k <= 60; ++k) {
    const Eigen::Vector3d off = trajectory(k);
    const cv::Mat l = left.render(tex, off, rng), r = right.render(tex, off, rng);
    const TrackedPoint& p = k == 0 ? tracker.init(l, r, seed) : tracker.track(l, r);
    ASSERT_TRUE(p.world.allFinite());
    if (!p.valid) continue;
    ++valid;
    const double e = (p.world - (X0 + off)).norm();
    sum2 += e * e;
  }
  const double rms = std::sqrt(sum2 / valid);
  std::printf("SSD on the paper trajectory (61 frames, ~50 mm/s): 3-D RMS %.4f mm, %d valid\n", rms, valid);
  EXPECT_EQ(valid, 61);
  EXPECT_LT(rms, 0.3);
}

}  // namespace
}  // namespace beatsim::vision
