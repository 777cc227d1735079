// tests/vision/distortion_models_test.cpp: every OpenCV distortion model (4, 5, 8, 12, 14
// coefficients) through the camera model, the rig file (1xN and Nx1), the import, rectification
// and triangulation, each checked against OpenCV's own projectPoints / undistortPoints /
// initUndistortRectifyMap on the same coefficients.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <random>

#include "tests/support/test_support.hpp"
#include "tests/vision/test_rigs.hpp"
#include "vision/camera.hpp"
#include "vision/rectify.hpp"
#include "vision/rig_import.hpp"
#include "vision/triangulate.hpp"

namespace beatsim::vision {
namespace {

cv::Mat to_cv(const Eigen::MatrixXd& e) {  // OpenCV's own copy, not beatsim's
  cv::Mat m;
  cv::eigen2cv(e, m);
  return m;
}

// Coefficients of realistic size for each model (k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 tau_x tau_y).
Eigen::VectorXd coefficients(int n, double scale) {
  const double all[14] = {-0.21, 0.12,  0.0012, -0.0008, -0.02,  0.05, -0.03,
                          0.01,  0.002, -0.001, -0.0015, 0.0007, 0.01, -0.008};
  Eigen::VectorXd D(n);
  for (int i = 0; i < n; ++i) D(i) = scale * all[i];
  return D;
}

StereoRig rig_with(int n) {
  StereoRig rig = test_render::distorted_rig();
  rig.left.D = coefficients(n, 1.0);
  rig.right.D = coefficients(n, 0.8);
  return rig;
}

cv::TermCriteria tight() { return {cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15}; }

class EveryModel : public ::testing::TestWithParam<int> {};

TEST_P(EveryModel, ProjectMatchesProjectPoints) {
  const StereoRig rig = rig_with(GetParam());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-60, 60), z(150, 350);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), z(rng));
    std::vector<cv::Point3d> obj{{X.x(), X.y(), X.z()}};
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), to_cv(rig.left.K), to_cv(rig.left.D), img);
    const Eigen::Vector2d p = project(rig.left, X);
    EXPECT_NEAR(p.x(), img[0].x, 1e-8);
    EXPECT_NEAR(p.y(), img[0].y, 1e-8);
  }
}

TEST_P(EveryModel, ToRectifiedMatchesUndistortPoints) {
  const Rectifier rect(rig_with(GetParam()));
  const auto& g = rect.geometry();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(20, 620), uy(20, 460);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    for (Side side : {Side::left, Side::right}) {
      const Camera& cam = side == Side::left ? rect.rig().left : rect.rig().right;
      std::vector<cv::Point2d> in{{p.x(), p.y()}}, out;
      cv::undistortPoints(in, out, to_cv(cam.K), to_cv(cam.D), side == Side::left ? g.R1 : g.R2,
                          side == Side::left ? g.P1 : g.P2, tight());
      const Eigen::Vector2d r = rect.to_rectified(side, p);
      EXPECT_NEAR(r.x(), out[0].x, 1e-6) << GetParam() << " coefficients";
      EXPECT_NEAR(r.y(), out[0].y, 1e-6) << GetParam() << " coefficients";
      EXPECT_NEAR((rect.to_original(side, r) - p).norm(), 0, 1e-6);
    }
  }
}

// The lookup tables honour the model: a spot drawn in the original image lands in the remapped image
// where cv::undistortPoints sends it.
TEST_P(EveryModel, RemapAgreesWithUndistortPoints) {
  const Rectifier rect(rig_with(GetParam()));
  const auto& g = rect.geometry();
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(100.3, 80.6), Eigen::Vector2d(500.7, 400.2)}) {
    cv::Mat img(480, 640, CV_32F, cv::Scalar(0));
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x)
        img.at<float>(y, x) =
            static_cast<float>(std::exp(-((x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y())) / 18.0));
    cv::Mat out;
    rect.rectify(Side::left, img, out);
    std::vector<cv::Point2d> in{{p.x(), p.y()}}, r;
    cv::undistortPoints(in, r, to_cv(rect.rig().left.K), to_cv(rect.rig().left.D), g.R1, g.P1, tight());
    const cv::Rect win(static_cast<int>(r[0].x) - 12, static_cast<int>(r[0].y) - 12, 25, 25);
    const cv::Moments m = cv::moments(out(win));
    EXPECT_NEAR(win.x + m.m10 / m.m00, r[0].x, 0.1);
    EXPECT_NEAR(win.y + m.m01 / m.m00, r[0].y, 0.1);
  }
}

// World points projected by OpenCV through the full model come back from rectify + triangulate.
TEST_P(EveryModel, TriangulatesOpenCVProjections) {
  const StereoRig rig = rig_with(GetParam());
  const Rectifier rect(rig);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-25, 25), dz(-10, 10);
  const Eigen::Matrix3d R_lw = rig.R_wl.transpose();
  const Eigen::Vector3d t_lw = -R_lw * rig.t_wl;
  cv::Mat rv_l, rv_r;
  cv::Rodrigues(to_cv(R_lw), rv_l);
  cv::Rodrigues(to_cv(rig.R * R_lw), rv_r);
  const cv::Mat tv_l = to_cv(t_lw), tv_r = to_cv(rig.R * t_lw + rig.T);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), dz(rng));
    std::vector<cv::Point3d> obj{{X.x(), X.y(), X.z()}};
    std::vector<cv::Point2d> pl, pr;
    cv::projectPoints(obj, rv_l, tv_l, to_cv(rig.left.K), to_cv(rig.left.D), pl);
    cv::projectPoints(obj, rv_r, tv_r, to_cv(rig.right.K), to_cv(rig.right.D), pr);
    const Triangulated t = triangulate(rect, rect.to_rectified(Side::left, {pl[0].x, pl[0].y}),
                                       rect.to_rectified(Side::right, {pr[0].x, pr[0].y}));
    ASSERT_TRUE(t.valid);
    EXPECT_NEAR((t.world - X).norm(), 0, 1e-6) << GetParam() << " coefficients";
    EXPECT_NEAR(t.row_residual, 0, 1e-6);
  }
}

// Written as a row, read back; also read as a column (other tools write Nx1).
TEST_P(EveryModel, RigFileRoundTripsRowsAndColumns) {
  const StereoRig rig = rig_with(GetParam());
  const auto dir = test::scratch_dir("models");
  write_rig(rig, dir / "rig.yaml");
  const StereoRig back = read_rig(dir / "rig.yaml");
  ASSERT_EQ(back.left.D.size(), GetParam());
  EXPECT_EQ(back.left.D, rig.left.D);
  EXPECT_EQ(back.right.D, rig.right.D);
  {
    cv::FileStorage fs((dir / "col.yaml").string(), cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480 << "K1" << to_cv(rig.left.K) << "D1"
       << to_cv(rig.left.D) << "K2" << to_cv(rig.right.K) << "D2" << to_cv(rig.right.D) << "R" << to_cv(rig.R)
       << "T" << to_cv(rig.T) << "R_wl" << to_cv(rig.R_wl) << "t_wl" << to_cv(rig.t_wl);
  }
  EXPECT_EQ(read_rig(dir / "col.yaml").right.D, rig.right.D);
  {
    cv::FileStorage fs((dir / "m1.yaml").string(), cv::FileStorage::WRITE);
    fs << "M1" << to_cv(rig.left.K) << "D1" << to_cv(rig.left.D) << "M2" << to_cv(rig.right.K) << "D2"
       << to_cv(rig.right.D).reshape(1, 1) << "R" << to_cv(rig.R) << "T" << to_cv(rig.T);
  }
  const StereoRig imported = import_m1d1_rig(dir / "m1.yaml", 640, 480);
  EXPECT_EQ(imported.left.D, rig.left.D);
  EXPECT_EQ(imported.right.D, rig.right.D);
}

INSTANTIATE_TEST_SUITE_P(OpenCV, EveryModel, ::testing::Values(4, 5, 8, 12, 14));

TEST(DistortionModels, AnotherCountIsNamed) {
  StereoRig rig = rig_with(5);
  rig.left.D = Eigen::VectorXd::Zero(6);
  try {
    validate_rig(rig, "mem");
    FAIL() << "a 6-coefficient distortion was accepted";
  } catch (const RigError& e) {
    EXPECT_NE(std::string(e.what()).find("'D1'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("6 coefficients"), std::string::npos) << e.what();
  }
  const auto dir = test::scratch_dir("bad");
  {
    cv::FileStorage fs((dir / "m1.yaml").string(), cv::FileStorage::WRITE);
    fs << "M1" << to_cv(rig.right.K) << "D1" << cv::Mat::zeros(3, 3, CV_64F) << "M2" << to_cv(rig.right.K)
       << "D2" << to_cv(rig.right.D) << "R" << to_cv(rig.R) << "T" << to_cv(rig.T);
  }
  EXPECT_THROW(import_m1d1_rig(dir / "m1.yaml", 640, 480), RigError);
}

}  // namespace
}  // namespace beatsim::vision
