// vision/detail/cv_eigen.hpp
// Eigen <-> cv::Mat (CV_64F) at the OpenCV calls of calibration, rectification and the rig file.
// OpenCV's cv::eigen2cv / cv::cv2eigen do the copy; to_eigen also takes OpenCV's 1 x 5
// distortion rows for Eigen's 5 x 1 columns.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <Eigen/Core>

namespace beatsim::vision::detail {

inline cv::Mat to_cv(const Eigen::MatrixXd& e) {
  cv::Mat m;
  cv::eigen2cv(e, m);
  return m;
}

// m must hold R * C numbers (any type OpenCV converts to double, any shape with that count).
template <int R, int C>
Eigen::Matrix<double, R, C> to_eigen(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::Matrix<double, R, C> e;
  cv::cv2eigen(d.reshape(1, R), e);
  return e;
}

// A distortion row or column of any length as an Eigen column.
inline Eigen::VectorXd to_eigen_vector(const cv::Mat& m) {
  cv::Mat d;
  m.reshape(1, static_cast<int>(m.total())).convertTo(d, CV_64F);
  Eigen::VectorXd e(static_cast<Eigen::Index>(d.rows));
  for (int i = 0; i < d.rows; ++i) e(i) = d.at<double>(i);
  return e;
}

}  // namespace beatsim::vision::detail
