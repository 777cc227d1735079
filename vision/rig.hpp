// vision/rig.hpp
// A calibrated stereo rig in OpenCV conventions, and its file format (a contract other tools and
// tests rely on): an OpenCV FileStorage YAML file with exactly the keys
//   image_width, image_height            int
//   K1, D1, K2, D2                       3x3 camera matrices; 1x5 distortion k1 k2 p1 p2 k3
//   R, T                                 right camera from left: X_r = R X_l + T (mm)
//   R_wl, t_wl                           world from left camera: X_w = R_wl X_l + t_wl (mm);
//                                        identity and zero when no world frame was calibrated
// Rectification maps are derived (vision/rectify.hpp), never stored as truth.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>

namespace beatsim::vision {

// Bad rig input: what() names the file, the key and the problem.
class RigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();                      // pixels
  Eigen::Matrix<double, 5, 1> D = Eigen::Matrix<double, 5, 1>::Zero();  // k1 k2 p1 p2 k3
};

struct StereoRig {
  int image_width = 0;
  int image_height = 0;
  Camera left, right;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();     // right from left
  Eigen::Vector3d T = Eigen::Vector3d::Zero();         // mm
  Eigen::Matrix3d R_wl = Eigen::Matrix3d::Identity();  // world from left
  Eigen::Vector3d t_wl = Eigen::Vector3d::Zero();      // mm

  double baseline() const { return T.norm(); }
};

// Reads and checks every key, shape and value (a rotation that is not one, a non-positive focal
// length, a non-finite entry, a missing or extra key). Throws RigError.
StereoRig read_rig(const std::filesystem::path& file);
void write_rig(const StereoRig& rig, const std::filesystem::path& file);

// Checks a rig in memory the same way; `origin` prefixes the messages.
void validate_rig(const StereoRig& rig, const std::string& origin);

}  // namespace beatsim::vision
