// vision/rectify.hpp
// Stereo rectification of a rig, built once: cv::stereoRectify (Bouguet's method, with
// CALIB_ZERO_DISPARITY so both rectified cameras share cx, cy) and fixed-point CV_16SC2 lookup
// tables from cv::initUndistortRectifyMap, applied to every frame with bilinear cv::remap.
// Single points go original -> rectified with cv::undistortPoints(R1, P1) and back by re-projecting
// the rectified ray through R1^T and the distortion model (every OpenCV model, vision/camera.hpp).
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>

#include "vision/rig.hpp"

namespace beatsim::vision {

// The rectifying rotations and projections (OpenCV stereoRectify outputs), all CV_64F.
struct RectifyGeometry {
  cv::Mat R1, R2, P1, P2, Q;
  cv::Size size;
};

struct RectifyOptions {
  // CALIB_ZERO_DISPARITY: both views share cx (the SurgT answer key). A verged rig (cameras toed in
  // on a near object, like the membrane rig at 250 mm) needs it off: each view then keeps its own
  // cx and the object stays in both rectified images; triangulation accounts for cx_l - cx_r.
  bool zero_disparity = false;
  double alpha = 0;  // 0 keeps only valid pixels, 1 keeps every source pixel, -1 OpenCV's default
};

// cv::stereoRectify(K1, D1, K2, D2, size, R, T, ..., flags, alpha).
RectifyGeometry stereo_rectify(const StereoRig& rig, const RectifyOptions& options);
// The SurgT convention: CALIB_ZERO_DISPARITY with the given alpha.
RectifyGeometry stereo_rectify(const StereoRig& rig, double alpha = 0);

enum class Side { left, right };

class Rectifier {
 public:
  explicit Rectifier(const StereoRig& rig, RectifyOptions options = {});

  const StereoRig& rig() const { return rig_; }
  const RectifyGeometry& geometry() const { return geometry_; }
  cv::Size size() const { return geometry_.size; }
  double focal() const { return geometry_.P1.at<double>(0, 0); }  // rectified f (px)
  double cx(Side side) const { return (side == Side::left ? geometry_.P1 : geometry_.P2).at<double>(0, 2); }
  double cy() const { return geometry_.P1.at<double>(1, 2); }
  // Rectified baseline term: P2(0,3) = f * Tx (Tx < 0 when the right camera is to the right).
  double f_tx() const { return geometry_.P2.at<double>(0, 3); }
  // Disparity x_l - x_r (px) of a point at depth z (mm) in the rectified frame.
  double disparity_at_depth(double z) const { return -f_tx() / z + cx(Side::left) - cx(Side::right); }

  // Whole image (bilinear, fixed-point maps; constant 0 border). `out` is reused when its size fits.
  // Throws std::invalid_argument when the image size disagrees with the rig.
  void rectify(Side side, const cv::Mat& image, cv::Mat& out) const;
  // Only the rectified rectangle `roi` (clipped to the image), for trackers that need a strip.
  // Returns the clipped rectangle actually filled; `out` gets its size.
  cv::Rect rectify_roi(Side side, const cv::Mat& image, cv::Rect roi, cv::Mat& out) const;

  // Single points: original (distorted) pixel -> rectified pixel, and back.
  Eigen::Vector2d to_rectified(Side side, const Eigen::Vector2d& original) const;
  Eigen::Vector2d to_original(Side side, const Eigen::Vector2d& rectified) const;

  // The rotation from the left camera frame to the rectified left frame (R1) as Eigen.
  const Eigen::Matrix3d& R1() const { return R1_; }

 private:
  StereoRig rig_;
  RectifyGeometry geometry_;
  cv::Mat map1_[2], map2_[2];  // CV_16SC2 + CV_16UC1 interpolation table, per side
  Eigen::Matrix3d R1_, R2_;
};

}  // namespace beatsim::vision
