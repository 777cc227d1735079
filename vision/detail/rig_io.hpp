// vision/detail/rig_io.hpp
// The distortion reader shared by the rig file (vision/rig.cpp) and the foreign-layout import
// (vision/rig_import.cpp): OpenCV's 4, 5, 8, 12 or 14 coefficients, stored as 1xN or Nx1.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <string>

namespace beatsim::vision::detail {

// Throws RigError naming origin and key when the node is not such a vector.
Eigen::VectorXd read_distortion(const cv::FileNode& node, const std::string& origin, const std::string& key);

}  // namespace beatsim::vision::detail
