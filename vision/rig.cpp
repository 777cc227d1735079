// vision/rig.cpp
// The rig file contract (vision/rig.hpp) with cv::FileStorage: every key present, no extra key,
// every shape and value checked, so a bad rig is named at load time, not discovered as a wrong depth.
#include "vision/rig.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "vision/detail/cv_eigen.hpp"
#include "vision/detail/rig_io.hpp"

namespace beatsim::vision {
namespace {

const std::set<std::string>& rig_keys() {
  static const std::set<std::string> keys{"image_width", "image_height", "K1",  "D1", "K2", "D2", "R",
                                          "T",           "R_wl",         "t_wl"};
  return keys;
}

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& what) {
  throw RigError(origin + ": key '" + key + "': " + what);
}

template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

void check_rotation(const Eigen::Matrix3d& R, const std::string& origin, const std::string& key) {
  if (!all_finite(R)) fail(origin, key, "has a non-finite entry");
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6)
    fail(origin, key, "is not a rotation (R^T R differs from I by " + std::to_string(ortho) + ")");
  const double det = R.determinant();
  if (std::abs(det - 1.0) > 1e-6)
    fail(origin, key, "is not a rotation (det " + std::to_string(det) + ", not +1)");
}

void check_camera(const Camera& cam, const std::string& origin, const std::string& kkey,
                  const std::string& dkey, int width, int height) {
  const Eigen::Matrix3d& K = cam.K;
  if (!all_finite(K)) fail(origin, kkey, "has a non-finite entry");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0)) fail(origin, kkey, "focal lengths fx, fy must be positive");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    fail(origin, kkey, "must be upper triangular with K(2,2) = 1 (fx s cx; 0 fy cy; 0 0 1)");
  if (width > 0 && height > 0 &&
      !(K(0, 2) > -width && K(0, 2) < 2.0 * width && K(1, 2) > -height && K(1, 2) < 2.0 * height))
    fail(origin, kkey, "principal point lies far outside the image");
  if (!is_distortion_count(cam.D.size()))
    fail(origin, dkey,
         "has " + std::to_string(cam.D.size()) + " coefficients; OpenCV's models have 4, 5, 8, 12 or 14");
  if (!all_finite(cam.D)) fail(origin, dkey, "has a non-finite entry");
}

// Reads an OpenCV matrix node. OpenCV allocates rows x cols before it reads the data, so a corrupt
// size ("cols: =", a huge number) is refused here before it can reach OpenCV.
cv::Mat read_cv_matrix(const cv::FileNode& node, const std::string& origin, const std::string& key) {
  if (!node.isMap() && !node.isSeq()) fail(origin, key, "must be an OpenCV matrix (!!opencv-matrix)");
  if (node.isMap()) {
    const cv::FileNode r = node["rows"], c = node["cols"], data = node["data"];
    if (!r.isInt() || !c.isInt() || static_cast<int>(r) < 1 || static_cast<int>(c) < 1 ||
        static_cast<int>(r) > 16 || static_cast<int>(c) > 16)
      fail(origin, key, "rows and cols must be small positive integers");
    if (!data.isSeq() || data.size() != static_cast<std::size_t>(static_cast<int>(r) * static_cast<int>(c)))
      fail(origin, key, "data must list rows x cols numbers");
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    fail(origin, key, std::string("cannot be read as a matrix: ") + e.what());
  }
  return m;
}

cv::Mat read_matrix(const cv::FileNode& node, const std::string& origin, const std::string& key, int rows,
                    int cols) {
  cv::Mat m = read_cv_matrix(node, origin, key);
  if (m.empty()) fail(origin, key, "must be an OpenCV matrix (!!opencv-matrix)");
  // Distortion and translation may be stored as a row or a column.
  if (m.rows * m.cols == rows * cols && (rows == 1 || cols == 1)) m = m.reshape(1, rows);
  if (m.rows != rows || m.cols != cols || m.channels() != 1)
    fail(origin, key,
         "must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " + std::to_string(m.rows) +
             "x" + std::to_string(m.cols) + (m.channels() != 1 ? " with several channels" : ""));
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return d;
}

using detail::to_cv;
using detail::to_eigen;

// A distortion vector stored as 1xN or Nx1, N one of OpenCV's model sizes.
Eigen::VectorXd distortion_from(const cv::FileNode& node, const std::string& origin, const std::string& key) {
  const cv::Mat m = read_cv_matrix(node, origin, key);
  if (m.empty() || m.channels() != 1 || (m.rows != 1 && m.cols != 1))
    fail(origin, key, "must be a 1xN or Nx1 matrix with N = 4, 5, 8, 12 or 14");
  const auto n = static_cast<Eigen::Index>(m.total());
  if (!is_distortion_count(n))
    fail(origin, key, "has " + std::to_string(n) + " coefficients; OpenCV's models have 4, 5, 8, 12 or 14");
  cv::Mat d;
  m.reshape(1, static_cast<int>(n)).convertTo(d, CV_64F);
  Eigen::VectorXd D(n);
  for (Eigen::Index i = 0; i < n; ++i) D(i) = d.at<double>(static_cast<int>(i));
  return D;
}

int read_int(const cv::FileNode& node, const std::string& origin, const std::string& key) {
  if (!node.isInt()) fail(origin, key, "must be an integer");
  return static_cast<int>(node);
}

}  // namespace

bool is_distortion_count(Eigen::Index n) { return n == 4 || n == 5 || n == 8 || n == 12 || n == 14; }

Eigen::VectorXd detail::read_distortion(const cv::FileNode& node, const std::string& origin,
                                        const std::string& key) {
  return distortion_from(node, origin, key);
}

void validate_rig(const StereoRig& rig, const std::string& origin) {
  if (rig.image_width <= 0) fail(origin, "image_width", "must be positive");
  if (rig.image_height <= 0) fail(origin, "image_height", "must be positive");
  check_camera(rig.left, origin, "K1", "D1", rig.image_width, rig.image_height);
  check_camera(rig.right, origin, "K2", "D2", rig.image_width, rig.image_height);
  check_rotation(rig.R, origin, "R");
  if (!all_finite(rig.T)) fail(origin, "T", "has a non-finite entry");
  if (!(rig.T.norm() > 0)) fail(origin, "T", "baseline is zero: the cameras coincide");
  check_rotation(rig.R_wl, origin, "R_wl");
  if (!all_finite(rig.t_wl)) fail(origin, "t_wl", "has a non-finite entry");
}

// Refuses, before OpenCV reads it, text that OpenCV 4.6's YAML parser cannot be trusted with: a
// file far larger than any rig, and a second %YAML directive (after "---" it loops forever).
void check_rig_text(const std::filesystem::path& file, const std::string& origin) {
  constexpr std::uintmax_t kMaxBytes = 1 << 20;
  if (std::filesystem::file_size(file) > kMaxBytes)
    throw RigError(origin + ": larger than 1 MB, not a rig file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.find("%YAML", 1) != std::string::npos)
    throw RigError(origin + ": a %YAML directive may stand only at the start of the file");
}

StereoRig read_rig(const std::filesystem::path& file) {
  const std::string origin = file.string();
  if (!std::filesystem::is_regular_file(file)) throw RigError(origin + ": rig file does not exist");
  check_rig_text(file, origin);
  cv::FileStorage fs;
  try {
    if (!fs.open(origin, cv::FileStorage::READ))
      throw RigError(origin + ": cannot open as an OpenCV YAML file");
  } catch (const RigError&) {
    throw;
  } catch (const std::exception& e) {  // cv::Exception, and std::length_error from a corrupt string
    throw RigError(origin + ": not a valid OpenCV YAML file: " + e.what());
  }
  const cv::FileNode root = fs.root();
  if (!root.isMap()) throw RigError(origin + ": top level must be a map of rig keys");
  for (const auto& key : root.keys())
    if (!rig_keys().count(key))
      fail(origin, key, "unknown key (allowed: image_width image_height K1 D1 K2 D2 R T R_wl t_wl)");
  for (const auto& key : rig_keys())
    if (root[key].empty() || root[key].isNone()) fail(origin, key, "is missing");

  StereoRig rig;
  rig.image_width = read_int(root["image_width"], origin, "image_width");
  rig.image_height = read_int(root["image_height"], origin, "image_height");
  rig.left.K = to_eigen<3, 3>(read_matrix(root["K1"], origin, "K1", 3, 3));
  rig.left.D = distortion_from(root["D1"], origin, "D1");
  rig.right.K = to_eigen<3, 3>(read_matrix(root["K2"], origin, "K2", 3, 3));
  rig.right.D = distortion_from(root["D2"], origin, "D2");
  rig.R = to_eigen<3, 3>(read_matrix(root["R"], origin, "R", 3, 3));
  rig.T = to_eigen<3, 1>(read_matrix(root["T"], origin, "T", 3, 1));
  rig.R_wl = to_eigen<3, 3>(read_matrix(root["R_wl"], origin, "R_wl", 3, 3));
  rig.t_wl = to_eigen<3, 1>(read_matrix(root["t_wl"], origin, "t_wl", 3, 1));
  validate_rig(rig, origin);
  return rig;
}

void write_rig(const StereoRig& rig, const std::filesystem::path& file) {
  validate_rig(rig, file.string());
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw std::invalid_argument(file.string() + ": cannot write the rig file");
  fs << "image_width" << rig.image_width << "image_height" << rig.image_height;
  fs << "K1" << to_cv(rig.left.K) << "D1" << to_cv(rig.left.D).reshape(1, 1);
  fs << "K2" << to_cv(rig.right.K) << "D2" << to_cv(rig.right.D).reshape(1, 1);
  fs << "R" << to_cv(rig.R) << "T" << to_cv(rig.T);
  fs << "R_wl" << to_cv(rig.R_wl) << "t_wl" << to_cv(rig.t_wl);
  fs.release();
}

}  // namespace beatsim::vision
