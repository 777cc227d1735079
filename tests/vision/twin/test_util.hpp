// Shared helpers of the twin tests: an independent intensity centroid and small scenes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

namespace beatsim::test {

// Intensity-weighted centroid of a dark blob near `guess` over a disc of `radius` px: weights
// max(0, level - I - floor), `level` the brightest value in the disc (the rubber) and `floor` a
// tenth of the contrast, so gentle shading of the rubber carries no weight.
inline Eigen::Vector2d dark_centroid(const cv::Mat& img, const Eigen::Vector2d& guess, double radius) {
  const int cx = static_cast<int>(std::lround(guess.x())), cy = static_cast<int>(std::lround(guess.y()));
  const int half = static_cast<int>(std::ceil(radius));
  const auto inside = [&](int x, int y) {
    return (x - guess.x()) * (x - guess.x()) + (y - guess.y()) * (y - guess.y()) <= radius * radius;
  };
  double level = 0, darkest = 255;
  for (int y = cy - half; y <= cy + half; ++y)
    for (int x = cx - half; x <= cx + half; ++x)
      if (inside(x, y)) {
        level = std::max(level, static_cast<double>(img.at<uchar>(y, x)));
        darkest = std::min(darkest, static_cast<double>(img.at<uchar>(y, x)));
      }
  const double floor = 0.1 * (level - darkest);
  double sw = 0, sx = 0, sy = 0;
  for (int y = cy - half; y <= cy + half; ++y)
    for (int x = cx - half; x <= cx + half; ++x) {
      if (!inside(x, y)) continue;
      const double w = std::max(0.0, level - img.at<uchar>(y, x) - floor);
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  return {sx / sw, sy / sw};
}

// Radius (px) of the centroid window for a dot of diameter `dot_mm` seen at `distance_mm` with
// focal length `f_px`: 1.6 times the dot's image radius, clear of neighbours and of the rim ring.
inline double dot_window(double f_px, double dot_mm = 3.0, double distance_mm = 250.0) {
  return 1.6 * f_px * dot_mm / 2 / distance_mm;
}

// The membrane scene's 31 dots: the 15 x 10 mm grid strictly inside the 39 mm disc.
inline std::vector<Eigen::Vector2d> paper_dots(double a = 39, double px = 15, double py = 10) {
  std::vector<Eigen::Vector2d> dots;
  for (int j = 10; j >= -10; --j)
    for (int i = -10; i <= 10; ++i) {
      const Eigen::Vector2d p(i * px, j * py);
      if (p.norm() < a - 1e-9) dots.push_back(p);
    }
  return dots;
}

}  // namespace beatsim::test
