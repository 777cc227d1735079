// vision/rig.hpp
// A calibrated stereo rig in OpenCV conventions, and its file format (a contract other tools and
// tests rely on): an OpenCV FileStorage YAML file with exactly the keys
//   image_width, image_height            int
//   K1, D1, K2, D2                       3x3 camera matrices; distortion as 1xN or Nx1 with N = 4, 5,
//                                        8, 12 or 14 (OpenCV's order, vision/camera.hpp)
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

// OpenCV's distortion vector: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tau_x tau_y]]]], i.e. 4, 5
// (standard), 8 (rational), 12 (thin prism) or 14 (tilted sensor) coefficients.
struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // pixels
  Eigen::VectorXd D = Eigen::VectorXd::Zero(5);     // see above
};

// True for the coefficient counts OpenCV defines: 4, 5, 8, 12, 14.
bool is_distortion_count(Eigen::Index n);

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
