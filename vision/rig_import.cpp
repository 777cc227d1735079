// vision/rig_import.cpp
#include "vision/rig_import.hpp"

#include <opencv2/core.hpp>

#include <string>

#include "vision/detail/rig_io.hpp"

namespace beatsim::vision {
namespace {

template <int R, int C>
Eigen::Matrix<double, R, C> read(const cv::FileStorage& fs, const std::string& origin,
                                 const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw RigError(origin + ": key '" + key + "': is missing");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    throw RigError(origin + ": key '" + key + "': cannot be read as a matrix: " + e.what());
  }
  if (m.total() != static_cast<size_t>(R * C) || m.channels() != 1)
    throw RigError(origin + ": key '" + key + "': must have " + std::to_string(R * C) + " entries");
  if (R == 1 || C == 1) m = m.reshape(1, R);
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::Matrix<double, R, C> e;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) e(i, j) = d.at<double>(i, j);
  return e;
}

Eigen::VectorXd distortion(const cv::FileStorage& fs, const std::string& origin, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw RigError(origin + ": key '" + key + "': is missing");
  return detail::read_distortion(node, origin, key);
}

}  // namespace

StereoRig import_m1d1_rig(const std::filesystem::path& file, int image_width, int image_height) {
  const std::string origin = file.string();
  if (!std::filesystem::is_regular_file(file)) throw RigError(origin + ": file does not exist");
  cv::FileStorage fs;
  try {
    if (!fs.open(origin, cv::FileStorage::READ))
      throw RigError(origin + ": cannot open as an OpenCV YAML file");
  } catch (const cv::Exception& e) {
    throw RigError(origin + ": not a valid OpenCV YAML/XML file: " + e.what());
  }
  StereoRig rig;
  rig.image_width = image_width;
  rig.image_height = image_height;
  rig.left.K = read<3, 3>(fs, origin, "M1");
  rig.left.D = distortion(fs, origin, "D1");
  rig.right.K = read<3, 3>(fs, origin, "M2");
  rig.right.D = distortion(fs, origin, "D2");
  rig.R = read<3, 3>(fs, origin, "R");
  rig.T = read<3, 1>(fs, origin, "T");
  validate_rig(rig, origin);
  return rig;
}

}  // namespace beatsim::vision
