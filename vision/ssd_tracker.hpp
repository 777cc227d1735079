// vision/ssd_tracker.hpp
// Correlation tracking of one surface point (paper 3.4): a 20 x 20 template around the point, SSD
// search in the left (original) image around the constant-velocity prediction, the point carried to
// rectified coordinates, SSD along one scanline of the rectified right image, triangulation.
// Sub-pixel in both images: the SSD peak (parabola) is refined by Lucas-Kanade (translation, inverse
// compositional, Baker & Matthews 2004, "Lucas-Kanade 20 years on"), in 2-D in the left image and
// along the row in the rectified right image.
// Template update with drift correction (Matthews, Ishikawa & Baker 2004, "The template update
// problem", strategy 3): the current template finds the point, then the FIRST template is aligned
// from there; when that alignment converges within drift_tolerance it defines the position and the
// template is refreshed at it, otherwise the template is not updated. The position is therefore
// always tied to the first frame's appearance, and errors do not accumulate from frame to frame.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>

#include "vision/rectify.hpp"
#include "vision/tracked.hpp"

namespace beatsim::vision {

struct ScanlineMatch {
  double x_right = 0;    // rectified right x of the match (px)
  double sharpness = 0;  // SSD curvature at the peak / (2 N var(template)): higher is sharper
  double residual = 0;   // SSD at the peak / (N var(template)): 0 is a perfect match
  bool valid = false;
};

// SSD of `templ` (CV_32F, centred on the point) along the rows of `strip` (CV_32F, the same height,
// its column 0 at rectified x = strip_x0 - (templ.cols - 1) / 2 relative to the centre). Returns the
// centre x of the best match with a parabola sub-pixel peak. `scores` is scratch.
ScanlineMatch scanline_ssd(const cv::Mat& templ, const cv::Mat& strip, double strip_x0, cv::Mat& scores);

// Convenience on two rectified 8-bit images: matches the size x size patch centred at `left`
// along its row of `right_rect`, disparities in [d_min, d_max].
ScanlineMatch match_along_scanline(const cv::Mat& left_rect, const cv::Mat& right_rect,
                                   const Eigen::Vector2d& left, int d_min, int d_max, int size = 20);

// Lucas-Kanade refinement of a translation: moves `centre` (px, in `image`) so that the `templ`-sized
// patch of `image` centred there matches `templ` (CV_32F) best in the least-squares sense, after
// removing the mean of both (a brightness offset does not bias it). x_only: along the row only (the
// rectified stereo search). Returns false when it does not converge or leaves the start by more than
// max_shift px; `residual` is the final SSD / (N var(templ)).
bool lucas_kanade_refine(const cv::Mat& image, const cv::Mat& templ, Eigen::Vector2d& centre, bool x_only,
                         double max_shift, double* residual = nullptr);

struct SsdParams {
  int template_size = 20;        // px (the paper's 20 x 20)
  int search_radius = 10;        // px around the prediction in the left image
  double depth_min = 20;         // mm: the first frame searches the disparities of this depth range
  double depth_max = 2000;       // mm
  int disparity_gate = 12;       // px around the previous disparity afterwards
  double drift_tolerance = 1.0;  // px between current- and first-template positions (the update test)
  double min_sharpness = 0.02;
  double max_residual = 0.8;
};

class SsdTracker {
 public:
  SsdTracker(const Rectifier& rectifier, SsdParams params = {});

  // seed: a pixel of the first left image as recorded (original, not rectified). Throws
  // std::invalid_argument when it is not at least one template inside the image.
  const TrackedPoint& init(const cv::Mat& left, const cv::Mat& right, const Eigen::Vector2d& seed);
  // Next frame, original 8-bit grey images.
  const TrackedPoint& track(const cv::Mat& left, const cv::Mat& right);

  const TrackedPoint& result() const { return result_; }
  const Eigen::Vector2d& position() const { return pos_; }  // left original px
  bool template_refreshed() const { return refreshed_; }    // this frame passed the drift test

 private:
  bool search_left(const cv::Mat& left, const cv::Mat& templ, const Eigen::Vector2d& centre, int radius,
                   Eigen::Vector2d& found, double& residual);
  void stereo(const cv::Mat& left, const cv::Mat& right, bool first);

  const Rectifier& rect_;
  SsdParams p_;
  Eigen::Vector2d pos_ = Eigen::Vector2d::Zero(), vel_ = Eigen::Vector2d::Zero();
  double disparity_ = 0;
  bool have_disparity_ = false, refreshed_ = false;
  cv::Mat first_, templ_, roi_f_, scores_, rect_patch_, rect_templ_, strip_, strip_f_, right_patch_;
  TrackedPoint result_;
};

}  // namespace beatsim::vision
