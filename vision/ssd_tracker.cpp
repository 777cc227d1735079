// vision/ssd_tracker.cpp
#include "vision/ssd_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

#include "vision/triangulate.hpp"

namespace beatsim::vision {
namespace {

// Vertex offset of the parabola through (-1, a), (0, b), (1, c), in [-0.5, 0.5].
double parabola_peak(double a, double b, double c) {
  const double denom = a - 2 * b + c;
  if (!(denom > 0)) return 0;
  return std::clamp(0.5 * (a - c) / denom, -0.5, 0.5);
}

double variance(const cv::Mat& m) {
  cv::Scalar mean, dev;
  cv::meanStdDev(m, mean, dev);
  return dev[0] * dev[0];
}

}  // namespace

bool lucas_kanade_refine(const cv::Mat& image, const cv::Mat& templ, Eigen::Vector2d& centre, bool x_only,
                         double max_shift, double* residual) {
  // Inverse compositional: the template's gradients and Hessian once, then p <- p - H^-1 sum g e.
  cv::Mat t = templ - cv::mean(templ)[0], gx, gy, warp;
  cv::Sobel(t, gx, CV_32F, 1, 0, 3, 1.0 / 8, 0, cv::BORDER_REPLICATE);
  cv::Sobel(t, gy, CV_32F, 0, 1, 3, 1.0 / 8, 0, cv::BORDER_REPLICATE);
  // The border rows and columns have one-sided gradients: leave them out.
  const cv::Rect in(1, 1, t.cols - 2, t.rows - 2);
  const double hxx = gx(in).dot(gx(in)), hyy = gy(in).dot(gy(in)), hxy = gx(in).dot(gy(in));
  const double det = hxx * hyy - hxy * hxy;
  if (!(hxx > 1e-6) || (!x_only && !(det > 1e-9 * hxx * hyy))) return false;
  const Eigen::Vector2d start = centre;
  const double n_var = static_cast<double>(t.total()) * std::max(variance(templ), 1e-6);
  for (int it = 0; it < 30; ++it) {
    cv::getRectSubPix(image, templ.size(),
                      cv::Point2f(static_cast<float>(centre.x()), static_cast<float>(centre.y())), warp,
                      CV_32F);
    cv::Mat e = warp - cv::mean(warp)[0] - t;
    const double bx = gx(in).dot(e(in)), by = gy(in).dot(e(in));
    Eigen::Vector2d dp = x_only ? Eigen::Vector2d(bx / hxx, 0)
                                : Eigen::Vector2d((hyy * bx - hxy * by) / det, (hxx * by - hxy * bx) / det);
    centre -= dp;
    if (!centre.allFinite() || (centre - start).norm() > max_shift) return false;
    if (dp.norm() < 1e-4) {
      if (residual) *residual = e(in).dot(e(in)) / n_var;
      return true;
    }
  }
  return false;
}

ScanlineMatch scanline_ssd(const cv::Mat& templ, const cv::Mat& strip, double strip_x0, cv::Mat& scores) {
  ScanlineMatch m;
  if (strip.rows != templ.rows || strip.cols < templ.cols + 2) return m;
  cv::matchTemplate(strip, templ, scores, cv::TM_SQDIFF);
  const float* s = scores.ptr<float>(0);
  int best = 0;
  for (int i = 1; i < scores.cols; ++i)
    if (s[i] < s[best]) best = i;
  if (best == 0 || best == scores.cols - 1) return m;  // the peak is at the search border
  const double n_var = static_cast<double>(templ.total()) * std::max(variance(templ), 1e-6);
  const double a = s[best - 1], b = s[best], c = s[best + 1];
  m.x_right = strip_x0 + best + parabola_peak(a, b, c);
  m.sharpness = (a - 2 * b + c) / (2 * n_var);
  m.residual = std::max(b, 0.0) / n_var;
  m.valid = std::isfinite(m.x_right) && std::isfinite(m.sharpness);
  return m;
}

ScanlineMatch match_along_scanline(const cv::Mat& left_rect, const cv::Mat& right_rect,
                                   const Eigen::Vector2d& left, int d_min, int d_max, int size) {
  cv::Mat templ, strip, scores;
  const double half = (size - 1) / 2.0;
  cv::getRectSubPix(left_rect, cv::Size(size, size),
                    cv::Point2f(static_cast<float>(left.x()), static_cast<float>(left.y())), templ, CV_32F);
  // Strip centres span x_left - d_max - 1 ... x_left - d_min + 1 (one extra each side for the parabola).
  const double x_lo = left.x() - d_max - 1, x_hi = left.x() - d_min + 1;
  const int width = static_cast<int>(std::ceil(x_hi - x_lo)) + size;
  const double cx = x_lo - half + (width - 1) / 2.0;
  cv::getRectSubPix(right_rect, cv::Size(width, size),
                    cv::Point2f(static_cast<float>(cx), static_cast<float>(left.y())), strip, CV_32F);
  return scanline_ssd(templ, strip, x_lo, scores);
}

SsdTracker::SsdTracker(const Rectifier& rectifier, SsdParams params) : rect_(rectifier), p_(params) {
  if (p_.template_size < 5 || p_.search_radius < 1 || !(p_.depth_min > 0) || !(p_.depth_max > p_.depth_min))
    throw std::invalid_argument(
        "SsdTracker: template size >= 5, search radius >= 1, 0 < depth_min < depth_max");
}

bool SsdTracker::search_left(const cv::Mat& left, const cv::Mat& templ, const Eigen::Vector2d& centre,
                             int radius, Eigen::Vector2d& found, double& residual) {
  const int T = p_.template_size;
  const double half = (T - 1) / 2.0;
  const int side = T + 2 * radius;
  // A float window centred (sub-pixel) on the prediction.
  cv::getRectSubPix(left, cv::Size(side, side),
                    cv::Point2f(static_cast<float>(centre.x()), static_cast<float>(centre.y())), roi_f_,
                    CV_32F);
  cv::matchTemplate(roi_f_, templ, scores_, cv::TM_SQDIFF);
  cv::Point best;
  double lo = 0;
  cv::minMaxLoc(scores_, &lo, nullptr, &best, nullptr);
  if (best.x == 0 || best.y == 0 || best.x == scores_.cols - 1 || best.y == scores_.rows - 1) return false;
  const auto at = [&](int dy, int dx) {
    return static_cast<double>(scores_.at<float>(best.y + dy, best.x + dx));
  };
  const double dx = parabola_peak(at(0, -1), at(0, 0), at(0, 1));
  const double dy = parabola_peak(at(-1, 0), at(0, 0), at(1, 0));
  // Window pixel (0,0) sits at centre - (side-1)/2; a match at (j,i) has its centre half a template further.
  const double x0 = centre.x() - (side - 1) / 2.0, y0 = centre.y() - (side - 1) / 2.0;
  found = Eigen::Vector2d(x0 + best.x + dx + half, y0 + best.y + dy + half);
  residual = std::max(lo, 0.0) / (static_cast<double>(templ.total()) * std::max(variance(templ), 1e-6));
  return found.allFinite();
}

const TrackedPoint& SsdTracker::init(const cv::Mat& left, const cv::Mat& right, const Eigen::Vector2d& seed) {
  if (left.size() != rect_.size() || right.size() != rect_.size())
    throw std::invalid_argument("SsdTracker: image size disagrees with the rig");
  const int T = p_.template_size;
  if (!seed.allFinite() || seed.x() < T || seed.y() < T || seed.x() > left.cols - T ||
      seed.y() > left.rows - T)
    throw std::invalid_argument("seed (" + std::to_string(seed.x()) + ", " + std::to_string(seed.y()) +
                                ") must lie at least one template (" + std::to_string(T) +
                                " px) inside the " + std::to_string(left.cols) + "x" +
                                std::to_string(left.rows) + " image");
  pos_ = seed;
  vel_.setZero();
  have_disparity_ = false;
  cv::getRectSubPix(left, cv::Size(T, T),
                    cv::Point2f(static_cast<float>(seed.x()), static_cast<float>(seed.y())), first_, CV_32F);
  first_.copyTo(templ_);
  result_ = TrackedPoint{};
  stereo(left, right, true);
  return result_;
}

const TrackedPoint& SsdTracker::track(const cv::Mat& left, const cv::Mat& right) {
  if (left.size() != rect_.size() || right.size() != rect_.size())
    throw std::invalid_argument("SsdTracker: image size disagrees with the rig");
  const Eigen::Vector2d predicted = pos_ + vel_;
  Eigen::Vector2d p_cur;
  double res_cur = 0;
  result_.valid = false;
  refreshed_ = false;
  if (!search_left(left, templ_, predicted, p_.search_radius, p_cur, res_cur) || res_cur > p_.max_residual) {
    vel_.setZero();  // lost: the next frame searches around the last position
    result_ = TrackedPoint{};
    return result_;
  }
  // Drift correction: align the first template from the current template's answer.
  Eigen::Vector2d p_first = p_cur;
  double res_first = 0;
  const bool corrected = lucas_kanade_refine(left, first_, p_first, false, p_.drift_tolerance, &res_first) &&
                         res_first <= p_.max_residual;
  Eigen::Vector2d next = p_first;
  if (!corrected) {
    // No update of the template; the current one gives the position of this frame.
    next = p_cur;
    lucas_kanade_refine(left, templ_, next, false, 1.0);
  }
  vel_ = next - pos_;
  pos_ = next;
  if (corrected) {
    cv::getRectSubPix(left, templ_.size(),
                      cv::Point2f(static_cast<float>(pos_.x()), static_cast<float>(pos_.y())), templ_,
                      CV_32F);
    refreshed_ = true;
  }
  stereo(left, right, false);
  return result_;
}

void SsdTracker::stereo(const cv::Mat& left, const cv::Mat& right, bool first) {
  const int T = p_.template_size;
  const double half = (T - 1) / 2.0;
  result_ = TrackedPoint{};
  const Eigen::Vector2d pl = rect_.to_rectified(Side::left, pos_);
  // The rectified-left template: remap a small block around the point, then centre it sub-pixel.
  const int margin = T / 2 + 3;
  const cv::Rect blk(static_cast<int>(std::floor(pl.x())) - margin,
                     static_cast<int>(std::floor(pl.y())) - margin, 2 * margin + 1, 2 * margin + 1);
  const cv::Rect got_l = rect_.rectify_roi(Side::left, left, blk, rect_patch_);
  if (got_l != blk) return;  // too close to the rectified border
  cv::getRectSubPix(rect_patch_, cv::Size(T, T),
                    cv::Point2f(static_cast<float>(pl.x() - blk.x), static_cast<float>(pl.y() - blk.y)),
                    rect_templ_, CV_32F);
  // The disparities of the depth range (cx_l - cx_r included when the views keep their own cx).
  int d_lo = static_cast<int>(std::floor(rect_.disparity_at_depth(p_.depth_max)));
  int d_hi = static_cast<int>(std::ceil(rect_.disparity_at_depth(p_.depth_min)));
  d_hi = std::min(d_hi, d_lo + rect_.size().width);
  if (!first && have_disparity_) {
    d_lo = static_cast<int>(std::floor(disparity_)) - p_.disparity_gate;
    d_hi = static_cast<int>(std::ceil(disparity_)) + p_.disparity_gate;
  }
  const double x_lo = pl.x() - d_hi - 1, x_hi = pl.x() - d_lo + 1;
  const cv::Rect band(static_cast<int>(std::floor(x_lo - half)) - 2,
                      static_cast<int>(std::floor(pl.y() - half)) - 2,
                      static_cast<int>(std::ceil(x_hi - x_lo)) + T + 5, T + 5);
  const cv::Rect got = rect_.rectify_roi(Side::right, right, band, strip_);
  if (got.empty() || got.height != band.height || got.width < T + 4) return;
  // Re-sample the band so that its rows line up with the template's (sub-pixel row pl.y).
  const int width = got.width - 4;
  const double cx = got.x + 2 + (width - 1) / 2.0;  // absolute centre x of the re-sampled strip
  cv::getRectSubPix(strip_, cv::Size(width, T),
                    cv::Point2f(static_cast<float>(cx - got.x), static_cast<float>(pl.y() - got.y)), strip_f_,
                    CV_32F);
  const double strip_first_centre = cx - (width - 1) / 2.0 + half;
  const ScanlineMatch m = scanline_ssd(rect_templ_, strip_f_, strip_first_centre, scores_);
  if (!m.valid || m.sharpness < p_.min_sharpness || m.residual > p_.max_residual) return;
  // Lucas-Kanade along the row from the parabola peak, on the rectified right block around it.
  Eigen::Vector2d pr(m.x_right, pl.y());
  const cv::Rect rblk(static_cast<int>(std::floor(pr.x())) - margin,
                      static_cast<int>(std::floor(pr.y())) - margin, 2 * margin + 1, 2 * margin + 1);
  if (rect_.rectify_roi(Side::right, right, rblk, right_patch_) == rblk) {
    Eigen::Vector2d local(pr.x() - rblk.x, pr.y() - rblk.y);
    if (lucas_kanade_refine(right_patch_, rect_templ_, local, true, 1.0)) pr.x() = local.x() + rblk.x;
  }
  const Triangulated tri = triangulate(rect_, pl, pr);
  if (!tri.valid) return;
  disparity_ = pl.x() - pr.x();
  have_disparity_ = true;
  result_.world = tri.world;
  result_.left = pl;
  result_.right = pr;
  result_.row_residual = 0;  // the scanline search is on the left row by construction
  result_.quality = m.sharpness;
  result_.valid = true;
}

}  // namespace beatsim::vision
