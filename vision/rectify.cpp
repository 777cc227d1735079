// vision/rectify.cpp
#include "vision/rectify.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "vision/camera.hpp"
#include "vision/detail/cv_eigen.hpp"

namespace beatsim::vision {
namespace {

using detail::to_cv;

int index(Side side) { return side == Side::left ? 0 : 1; }

}  // namespace

RectifyGeometry stereo_rectify(const StereoRig& rig, double alpha) {
  RectifyOptions o;
  o.zero_disparity = true;
  o.alpha = alpha;
  return stereo_rectify(rig, o);
}

RectifyGeometry stereo_rectify(const StereoRig& rig, const RectifyOptions& options) {
  validate_rig(rig, "stereo_rectify");
  RectifyGeometry g;
  g.size = cv::Size(rig.image_width, rig.image_height);
  cv::stereoRectify(to_cv(rig.left.K), to_cv(rig.left.D).reshape(1, 1), to_cv(rig.right.K),
                    to_cv(rig.right.D).reshape(1, 1), g.size, to_cv(rig.R), to_cv(rig.T), g.R1, g.R2, g.P1,
                    g.P2, g.Q, options.zero_disparity ? cv::CALIB_ZERO_DISPARITY : 0, options.alpha, g.size);
  return g;
}

Rectifier::Rectifier(const StereoRig& rig, RectifyOptions options)
    : rig_(rig), geometry_(stereo_rectify(rig, options)) {
  const Camera* cams[2] = {&rig_.left, &rig_.right};
  const cv::Mat* Rs[2] = {&geometry_.R1, &geometry_.R2};
  const cv::Mat* Ps[2] = {&geometry_.P1, &geometry_.P2};
  for (int s = 0; s < 2; ++s)
    cv::initUndistortRectifyMap(to_cv(cams[s]->K), to_cv(cams[s]->D).reshape(1, 1), *Rs[s], *Ps[s],
                                geometry_.size, CV_16SC2, map1_[s], map2_[s]);
  R1_ = detail::to_eigen<3, 3>(geometry_.R1);
  R2_ = detail::to_eigen<3, 3>(geometry_.R2);
}

void Rectifier::rectify(Side side, const cv::Mat& image, cv::Mat& out) const {
  if (image.size() != geometry_.size)
    throw std::invalid_argument("image of " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                " px disagrees with the rig's " + std::to_string(geometry_.size.width) + "x" +
                                std::to_string(geometry_.size.height));
  const int s = index(side);
  cv::remap(image, out, map1_[s], map2_[s], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

cv::Rect Rectifier::rectify_roi(Side side, const cv::Mat& image, cv::Rect roi, cv::Mat& out) const {
  if (image.size() != geometry_.size)
    throw std::invalid_argument("image size disagrees with the rig (" + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + ")");
  roi &= cv::Rect(cv::Point(0, 0), geometry_.size);
  if (roi.empty()) {
    out.release();
    return roi;
  }
  const int s = index(side);
  cv::remap(image, out, map1_[s](roi), map2_[s](roi), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return roi;
}

Eigen::Vector2d Rectifier::to_rectified(Side side, const Eigen::Vector2d& original) const {
  const Camera& cam = side == Side::left ? rig_.left : rig_.right;
  // The same as cv::undistortPoints(pt, K, D, R1, P1) with the full distortion model, written out
  // so the hot path does not allocate.
  const auto& K = cam.K;
  const double y0 = (original.y() - K(1, 2)) / K(1, 1);
  const double x0 = (original.x() - K(0, 2) - K(0, 1) * y0) / K(0, 0);
  const Eigen::Vector2d n = remove_distortion(cam.D, {x0, y0});
  const double x = n.x(), y = n.y();
  const Eigen::Vector3d ray = (side == Side::left ? R1_ : R2_) * Eigen::Vector3d(x, y, 1);
  const cv::Mat& P = side == Side::left ? geometry_.P1 : geometry_.P2;
  const double u = ray.x() / ray.z(), v = ray.y() / ray.z();
  return {P.at<double>(0, 0) * u + P.at<double>(0, 2), P.at<double>(1, 1) * v + P.at<double>(1, 2)};
}

Eigen::Vector2d Rectifier::to_original(Side side, const Eigen::Vector2d& rectified) const {
  const cv::Mat& P = side == Side::left ? geometry_.P1 : geometry_.P2;
  const Eigen::Vector3d ray((rectified.x() - P.at<double>(0, 2)) / P.at<double>(0, 0),
                            (rectified.y() - P.at<double>(1, 2)) / P.at<double>(1, 1), 1);
  const Eigen::Vector3d cam_ray = (side == Side::left ? R1_ : R2_).transpose() * ray;
  return project(side == Side::left ? rig_.left : rig_.right, cam_ray);
}

}  // namespace beatsim::vision
