// tests/vision/render_dots.hpp
// Test-only renderer of dotted-membrane stereo images, independent of the tracker: every pixel is
// supersampled 4x4, its ray found with cv::undistortPoints (OpenCV, not beatsim), intersected with
// the dot's plane and tested against the dot's disc; then blur, gain (lighting) and noise.
#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "tests/vision/test_rigs.hpp"
#include "vision/camera.hpp"
#include "vision/rig.hpp"

namespace beatsim::vision::test_render {

inline std::vector<Eigen::Vector2d> grid_layout() {
  std::vector<Eigen::Vector2d> dots;
  for (int j = -3; j <= 3; ++j)
    for (int i = -2; i <= 2; ++i)
      if (std::hypot(15.0 * i, 10.0 * j) < 36) dots.emplace_back(15.0 * i, 10.0 * j);
  return dots;
}

inline cv::Mat to_cv(const Eigen::MatrixXd& e) {
  cv::Mat m(static_cast<int>(e.rows()), static_cast<int>(e.cols()), CV_64F);
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) m.at<double>(i, j) = e(i, j);
  return m;
}

// Renders discs of radius `radius` (mm) centred at `centres` (world mm), each in a plane z = const,
// seen by one camera (cam_from_world: X_c = Rcw X_w + tcw). Dark background 40, dots 210, times gain.
inline cv::Mat render(const Camera& cam, const Eigen::Matrix3d& Rcw, const Eigen::Vector3d& tcw,
                      const std::vector<Eigen::Vector3d>& centres, double radius, double gain,
                      std::mt19937& rng) {
  cv::Mat img(480, 640, CV_32F, cv::Scalar(40));
  const Eigen::Matrix3d Rwc = Rcw.transpose();
  const Eigen::Vector3d cam_centre = -Rwc * tcw;
  const cv::Mat K = to_cv(cam.K), D = to_cv(cam.D).reshape(1, 1);
  for (const Eigen::Vector3d& c : centres) {
    const Eigen::Vector3d xc = Rcw * c + tcw;
    const Eigen::Vector2d uv = project(cam, xc);  // only to find the pixel box
    const double r_px = radius * cam.K(0, 0) / xc.z() + 3;
    std::vector<cv::Point2d> sub, rays;
    std::vector<cv::Point> pix;
    for (int y = static_cast<int>(uv.y() - r_px); y <= static_cast<int>(uv.y() + r_px); ++y)
      for (int x = static_cast<int>(uv.x() - r_px); x <= static_cast<int>(uv.x() + r_px); ++x) {
        if (x < 0 || y < 0 || x >= 640 || y >= 480) continue;
        pix.emplace_back(x, y);
        for (int sy = 0; sy < 4; ++sy)
          for (int sx = 0; sx < 4; ++sx) sub.emplace_back(x - 0.375 + 0.25 * sx, y - 0.375 + 0.25 * sy);
      }
    if (sub.empty()) continue;
    cv::undistortPoints(sub, rays, K, D, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    for (size_t p = 0; p < pix.size(); ++p) {
      int hits = 0;
      for (int s = 0; s < 16; ++s) {
        const cv::Point2d& r = rays[16 * p + static_cast<size_t>(s)];
        const Eigen::Vector3d dir = Rwc * Eigen::Vector3d(r.x, r.y, 1);
        const double lambda = (c.z() - cam_centre.z()) / dir.z();
        const Eigen::Vector3d hit = cam_centre + lambda * dir;
        if ((hit - c).head<2>().norm() <= radius) ++hits;
      }
      img.at<float>(pix[p]) += static_cast<float>(170.0 * hits / 16.0);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
  std::normal_distribution<float> noise(0.f, 2.f);
  for (auto it = img.begin<float>(); it != img.end<float>(); ++it)
    *it = *it * static_cast<float>(gain) + noise(rng);
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

// A reference deformation of the membrane: a smooth bump that grows over the frames.
inline std::vector<Eigen::Vector3d> deformed(const std::vector<Eigen::Vector2d>& layout, double amplitude) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& d : layout) {
    const double r2 = d.squaredNorm();
    out.emplace_back(d.x() + 0.02 * amplitude * d.y(), d.y(), amplitude * std::exp(-r2 / (2 * 20.0 * 20.0)));
  }
  return out;
}

// Left and right images of dots (world mm) seen by the rig.
inline std::pair<cv::Mat, cv::Mat> render_pair(const StereoRig& rig, const std::vector<Eigen::Vector3d>& c,
                                               double radius, double gain, std::mt19937& rng) {
  const Eigen::Matrix3d Rlw = rig.R_wl.transpose();
  const Eigen::Vector3d tlw = -Rlw * rig.t_wl;
  return {render(rig.left, Rlw, tlw, c, radius, gain, rng),
          render(rig.right, rig.R * Rlw, rig.R * tlw + rig.T, c, radius, gain, rng)};
}

}  // namespace beatsim::vision::test_render
