// tests/vision/rectify_test.cpp: projection, rectification maps, point mappings, triangulation,
// and the SurgT rectification answer key.
#include "vision/rectify.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <random>

#include "tests/support/test_support.hpp"
#include "tests/vision/test_rigs.hpp"
#include "vision/camera.hpp"
#include "vision/rig_import.hpp"
#include "vision/triangulate.hpp"

namespace beatsim::vision {
namespace {

using test_render::distorted_rig;

cv::Mat to_cv(const Eigen::MatrixXd& e) {  // OpenCV's own copy, not beatsim's
  cv::Mat m;
  cv::eigen2cv(e, m);
  return m;
}

TEST(Camera, ProjectMatchesOpenCV) {
  const StereoRig rig = distorted_rig();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-60, 60), z(150, 350);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), z(rng));
    std::vector<cv::Point3d> obj{{X.x(), X.y(), X.z()}};
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), to_cv(rig.left.K),
                      to_cv(rig.left.D).reshape(1, 1), img);
    const Eigen::Vector2d p = project(rig.left, X);
    EXPECT_NEAR(p.x(), img[0].x, 1e-9);
    EXPECT_NEAR(p.y(), img[0].y, 1e-9);
  }
}

TEST(Rectify, PointMappingsMatchUndistortPointsAndRoundTrip) {
  const Rectifier rect(distorted_rig());
  const auto& g = rect.geometry();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(20, 620), uy(20, 460);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    for (Side side : {Side::left, Side::right}) {
      const Camera& cam = side == Side::left ? rect.rig().left : rect.rig().right;
      std::vector<cv::Point2d> in{{p.x(), p.y()}}, out;
      cv::undistortPoints(in, out, to_cv(cam.K), to_cv(cam.D).reshape(1, 1), side == Side::left ? g.R1 : g.R2,
                          side == Side::left ? g.P1 : g.P2,
                          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
      const Eigen::Vector2d r = rect.to_rectified(side, p);
      EXPECT_NEAR(r.x(), out[0].x, 1e-6);
      EXPECT_NEAR(r.y(), out[0].y, 1e-6);
      const Eigen::Vector2d back = rect.to_original(side, r);
      EXPECT_NEAR((back - p).norm(), 0, 1e-6);
    }
  }
}

// The lookup tables and the single-point mapping agree: a bright spot drawn in the original image
// lands in the remapped image where to_rectified says.
TEST(Rectify, RemapAgreesWithPointMapping) {
  const Rectifier rect(distorted_rig());
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(100.3, 80.6), Eigen::Vector2d(500.7, 400.2), Eigen::Vector2d(321.1, 239.9)}) {
    cv::Mat img(480, 640, CV_32F, cv::Scalar(0));
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x) {
        const double d2 = (x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y());
        img.at<float>(y, x) = static_cast<float>(std::exp(-d2 / (2 * 3.0 * 3.0)));
      }
    cv::Mat out;
    rect.rectify(Side::left, img, out);
    const Eigen::Vector2d r = rect.to_rectified(Side::left, p);
    const cv::Rect win(static_cast<int>(r.x()) - 12, static_cast<int>(r.y()) - 12, 25, 25);
    const cv::Moments m = cv::moments(out(win));
    const double cx = win.x + m.m10 / m.m00, cy = win.y + m.m01 / m.m00;
    EXPECT_NEAR(cx, r.x(), 0.1);
    EXPECT_NEAR(cy, r.y(), 0.1);
  }
}

TEST(Rectify, WrongImageSizeIsAClearError) {
  const Rectifier rect(distorted_rig());
  cv::Mat out;
  EXPECT_THROW(rect.rectify(Side::left, cv::Mat(240, 320, CV_8U), out), std::invalid_argument);
}

// Ground truth: project known 3-D points through the (distorted) model, then rectify and triangulate.
TEST(Triangulate, RecoversWorldPointsWithZeroRowResidual) {
  const StereoRig rig = distorted_rig();
  const Rectifier rect(rig);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-30, 30), z(-5, 5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d Xw(u(rng), u(rng), z(rng));
    const Eigen::Vector2d l = project(rig.left, world_to_left(rig, Xw));
    const Eigen::Vector2d r = project(rig.right, world_to_right(rig, Xw));
    const Triangulated t =
        triangulate(rect, rect.to_rectified(Side::left, l), rect.to_rectified(Side::right, r));
    ASSERT_TRUE(t.valid);
    EXPECT_NEAR((t.world - Xw).norm(), 0, 1e-6);
    EXPECT_NEAR(t.row_residual, 0, 1e-6);
  }
  const Triangulated bad = triangulate(rect, {300, 200}, {400, 200});  // negative disparity
  EXPECT_FALSE(bad.valid);
  EXPECT_TRUE(bad.world.allFinite());
}

// SOURCES.md: rectify.yaml is stereoRectify(..., CALIB_ZERO_DISPARITY, alpha 0, 1280x1024).
TEST(SurgT, ReproducesTheRectificationAnswerKey) {
  BEATSIM_REQUIRE_DATA("surgt_endoscope_stereo_sample");
  const auto dir = test::data_dir() / "surgt_endoscope_stereo_sample";
  const StereoRig rig = import_m1d1_rig(dir / "calibration.yaml", 1280, 1024);
  const RectifyGeometry g = stereo_rectify(rig, 0);
  // rectify.yaml is plain YAML (nested lists), not OpenCV FileStorage: read the numbers per key.
  std::map<std::string, std::vector<double>> key;
  {
    std::ifstream in(dir / "rectify.yaml");
    ASSERT_TRUE(in.good());
    std::string line, current;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] != '-' && line[0] != ' ') {
        current = line.substr(0, line.find(':'));
        const std::string rest = line.substr(line.find(':') + 1);
        if (rest.find_first_not_of(' ') != std::string::npos) key[current].push_back(std::stod(rest));
        continue;
      }
      size_t pos = 0;  // skip the list markers "- - " / "  - "
      while (pos < line.size() &&
             (line[pos] == ' ' || (line[pos] == '-' && pos + 1 < line.size() && line[pos + 1] == ' ')))
        ++pos;
      key[current].push_back(std::stod(line.substr(pos)));
    }
  }
  const auto expect_same = [&](const std::string& name, const cv::Mat& m) {
    const auto& want = key[name];
    ASSERT_EQ(want.size(), m.total()) << name;
    for (int i = 0; i < m.rows; ++i)
      for (int j = 0; j < m.cols; ++j) {
        const double w = want[static_cast<size_t>(i * m.cols + j)];
        EXPECT_NEAR(m.at<double>(i, j), w, 1e-12 * std::max(1.0, std::abs(w)))
            << name << "(" << i << "," << j << ")";
      }
  };
  expect_same("P1", g.P1);
  expect_same("P2", g.P2);
  expect_same("R1", g.R1);
  expect_same("R2", g.R2);
  expect_same("Q", g.Q);
  ASSERT_EQ(key["baseline_mm"].size(), 1u);
  EXPECT_NEAR(rig.baseline(), key["baseline_mm"][0], 1e-6);
}

TEST(RigImport, NamesAMissingKey) {
  const auto path = test::scratch_dir("import_missing") / "calib.yaml";
  {
    cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
    fs << "M1" << cv::Mat::eye(3, 3, CV_64F);
  }
  try {
    import_m1d1_rig(path, 640, 480);
    FAIL();
  } catch (const RigError& e) {
    EXPECT_NE(std::string(e.what()).find("'D1': is missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace beatsim::vision
