// The twin's camera model against OpenCV's own, and the derived default rig.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "vision/twin/camera.hpp"
#include "vision/twin/rig.hpp"

namespace beatsim::vision {
namespace {

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

// cv::projectPoints of world points through one camera of the rig.
std::vector<cv::Point2d> opencv_project(const Camera& cam, const CameraPose& pose,
                                        const std::vector<Eigen::Vector3d>& X) {
  const Eigen::Matrix3d R_cw = pose.R_wc.transpose();
  const Eigen::Vector3d t_cw = -R_cw * pose.centre;
  cv::Mat rvec;
  cv::Rodrigues(to_cv(R_cw), rvec);
  std::vector<cv::Point3d> obj;
  for (const auto& p : X) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> px;
  cv::projectPoints(obj, rvec, to_cv(t_cw), to_cv(cam.K), to_cv(cam.D.transpose()), px);
  return px;
}

TEST(TwinCamera, ProjectionsAgreeWithOpenCV) {
  const StereoRig rig = make_twin_rig({});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-45, 45);
  std::vector<Eigen::Vector3d> X;
  for (int i = 0; i < 200; ++i) X.emplace_back(u(rng), u(rng), 0.3 * u(rng));
  const auto L = opencv_project(rig.left, left_pose(rig), X);
  const auto R = opencv_project(rig.right, right_pose(rig), X);
  for (std::size_t i = 0; i < X.size(); ++i) {
    const PointTruth t = observe(rig, X[i]);
    EXPECT_NEAR(t.left.x(), L[i].x, 1e-8);
    EXPECT_NEAR(t.left.y(), L[i].y, 1e-8);
    EXPECT_NEAR(t.right.x(), R[i].x, 1e-8);
    EXPECT_NEAR(t.right.y(), R[i].y, 1e-8);
  }
}

TEST(TwinCamera, PixelRayInvertsTheDistortedProjection) {
  Camera cam;
  cam.K << 1000, 0.5, 330, 0, 1003, 236, 0, 0, 1;
  cam.D << -0.25, 0.12, 1e-3, -2e-3, -0.02;  // stronger than the default rig's
  for (double y = 0; y < 480; y += 37.5)
    for (double x = 0; x < 640; x += 41.25) {
      const auto ray = pixel_ray(cam, Eigen::Vector2d(x, y));
      ASSERT_TRUE(ray.has_value()) << x << "," << y;
      EXPECT_NEAR(ray->norm(), 1.0, 1e-12);
      const Eigen::Vector2d back = project_distorted(cam, 250 * *ray);
      EXPECT_NEAR(back.x(), x, 1e-8);
      EXPECT_NEAR(back.y(), y, 1e-8);
    }
}

TEST(TwinCamera, PointsBehindTheCameraAreNotSeenAndStayFinite) {
  const StereoRig rig = make_twin_rig({});
  const PointTruth t = observe(rig, Eigen::Vector3d(0, -200, 600));  // above and behind the rig
  EXPECT_FALSE(t.in_left);
  EXPECT_FALSE(t.in_right);
  EXPECT_TRUE(t.left.allFinite() && t.right.allFinite());
}

TEST(TwinRig, DefaultRigIsDerivedFromTheLensAndPlacement) {
  const TwinRigSpec spec;
  const StereoRig rig = make_twin_rig(spec);
  EXPECT_EQ(rig.image_width, 640);
  EXPECT_EQ(rig.image_height, 480);
  EXPECT_NEAR(rig.left.K(0, 0), spec.lens_focal_mm / (spec.pixel_pitch_um * 1e-3), 1e-9);
  EXPECT_NEAR(rig.right.K(0, 0) / rig.left.K(0, 0), 1 + spec.focal_mismatch, 1e-12);
  EXPECT_NEAR(rig.baseline(), spec.baseline, 1e-9);
  EXPECT_LT(rig.T.x(), 0);  // the right camera sits to the right of the left one
  for (const Eigen::Matrix3d& R : {rig.R, rig.R_wl}) {
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
  // Both optical axes pass through the membrane centre, about 250 mm away.
  for (const CameraPose& p : {left_pose(rig), right_pose(rig)}) {
    const Eigen::Vector3d axis = p.R_wc.col(2);
    EXPECT_LT((p.centre + axis * p.centre.norm()).norm(), 1e-9);
    EXPECT_NEAR(p.centre.norm(), std::hypot(spec.distance, spec.baseline / 2), 1e-9);
  }
  // Verge: the optical axes meet at 2 atan(b / 2d).
  const double verge = std::acos(rig.R(2, 2));
  EXPECT_NEAR(verge, 2 * std::atan(spec.baseline / 2 / spec.distance), 1e-9);
  // The disc's centre is seen near the middle of both images.
  const PointTruth c = observe(rig, Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.left.x(), 320, 10);
  EXPECT_NEAR(c.right.y(), 240, 10);
}

TEST(TwinRig, BadSpecsNameTheField) {
  TwinRigSpec s;
  s.lens_focal_mm = 16;  // the disc no longer fits
  try {
    make_twin_rig(s);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("field of view"), std::string::npos) << e.what();
  }
  s = {};
  s.baseline = -1;
  EXPECT_THROW(make_twin_rig(s), std::invalid_argument);
  s = {};
  s.distance = std::nan("");
  EXPECT_THROW(make_twin_rig(s), std::invalid_argument);
  s = {};
  s.k1 = 3;
  EXPECT_THROW(make_twin_rig(s), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::vision
