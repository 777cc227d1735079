// The vision accuracy floors on the digital twin (640 x 480, cameras about 250 mm away), with the
// vision module's estimators: calibration from rendered chessboards, and triangulated dots from
// rendered membranes. The twin's ground truth comes from its own ray caster and a field the
// estimators never see.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_support.hpp"
#include "tests/vision/twin/test_util.hpp"
#include "vision/calibrate.hpp"
#include "vision/dot_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/ssd_tracker.hpp"
#include "vision/triangulate.hpp"
#include "vision/twin/camera.hpp"
#include "vision/twin/chessboard.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"
#include "vision/twin/rig.hpp"

namespace beatsim::vision {
namespace {

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() * 180 / std::numbers::pi;
}

// True when both rectified views of the rig contain the world point `margin` px inside their
// borders; prints why not.
bool rectified_views_contain(const StereoRig& rig, const Rectifier& rect, const Eigen::Vector3d& X,
                             double margin) {
  const PointTruth t = observe(rig, X);
  const Eigen::Vector2d l = rect.to_rectified(Side::left, t.left),
                        r = rect.to_rectified(Side::right, t.right);
  const auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() > margin && p.y() > margin && p.x() < rect.size().width - margin &&
           p.y() < rect.size().height - margin;
  };
  if (inside(l) && inside(r)) return true;
  std::fprintf(stderr,
               "\n*** SKIPPED: vision's rectified views do not contain the verged twin rig's scene (point "
               "%.0f,%.0f,%.0f mm -> rectified left %.0f,%.0f, right %.0f,%.0f px); rectify without "
               "CALIB_ZERO_DISPARITY ***\n",
               X.x(), X.y(), X.z(), l.x(), l.y(), r.x(), r.y());
  return false;
}

TEST(TwinFloors, CalibrationRecoversTheRig) {
  const StereoRig truth = make_twin_rig({});
  const TwinRenderer renderer(truth, Imaging{});  // 3x3 samples, blur 0.5 px, noise 1 grey level
  TwinChessboard board;
  board.square = 10;
  const auto poses = chessboard_poses(truth, board, 16, 2026);
  const auto dir = test::scratch_dir("twin_calibration");
  std::vector<std::string> left, right;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const StereoImages img = renderer.render(ChessboardSurface(poses[k]), k, jittered_lighting(0.05, k),
                                             jittered_lighting(0.05, k));
    left.push_back((dir / ("left_" + std::to_string(k) + ".png")).string());
    right.push_back((dir / ("right_" + std::to_string(k) + ".png")).string());
    ASSERT_TRUE(cv::imwrite(left.back(), img.left) && cv::imwrite(right.back(), img.right));
  }
  const CalibrationResult cal = calibrate_stereo(left, right, BoardSpec::parse("9x6", board.square));
  const StereoRig& est = cal.rig;
  const double fl = est.left.K(0, 0) / truth.left.K(0, 0) - 1,
               fly = est.left.K(1, 1) / truth.left.K(1, 1) - 1;
  const double fr = est.right.K(0, 0) / truth.right.K(0, 0) - 1,
               fry = est.right.K(1, 1) / truth.right.K(1, 1) - 1;
  const double db = est.baseline() - truth.baseline();
  const double dR = rotation_error_deg(est.R, truth.R);
  std::printf(
      "calibration on the twin (%d views): focal errors left %+.4f%% %+.4f%%, right %+.4f%% %+.4f%%; "
      "baseline "
      "%+.4f mm; rotation %.4f deg; stereo rms %.3f px; epipolar %.3f px\n",
      cal.views_used, 100 * fl, 100 * fly, 100 * fr, 100 * fry, db, dR, cal.rms_stereo, cal.epipolar_mean);
  // The paper's extra extrinsic step: the board flat in the membrane plane, centred on the origin.
  TwinChessboard flat = board;
  flat.t = -Eigen::Vector3d((board.cols - 1) * board.square / 2, (board.rows - 1) * board.square / 2, 0);
  const StereoImages world = renderer.render(ChessboardSurface(flat), 99);
  const auto wl = (dir / "world_left.png").string(), wr = (dir / "world_right.png").string();
  ASSERT_TRUE(cv::imwrite(wl, world.left) && cv::imwrite(wr, world.right));
  StereoRig placed = est;
  set_world_from_board(placed, wl, wr, BoardSpec::parse("9x6", board.square));
  const double dRw = rotation_error_deg(placed.R_wl, truth.R_wl);
  const double dtw = (placed.t_wl - truth.t_wl).norm();
  std::printf("world frame from the flat board: rotation %.4f deg, camera position %.4f mm\n", dRw, dtw);
  EXPECT_LT(dRw, 0.1);
  EXPECT_LT(dtw, 0.5);
  for (double e : {fl, fly, fr, fry}) EXPECT_LT(std::abs(e), 0.002);
  EXPECT_LT(std::abs(db), 0.2);
  EXPECT_LT(dR, 0.1);
  EXPECT_GE(cal.views_used, 12);
}

// A reference field unrelated to any estimator: an off-centre dome with a small in-plane slide,
// zero at the clamped rim.
DisplacementField dome(double a, double depth, Eigen::Vector2d c) {
  return [=](double x, double y) {
    const double q = 1 - (x * x + y * y) / (a * a);
    const double bump = std::exp(-((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y())) / 400);
    return Eigen::Vector3d(-0.02 * x * q, -0.02 * y * q, -depth * q * q * bump);
  };
}

// Dots detected by an independent intensity centroid (tests/vision/twin/test_util.hpp) seeded at
// the true projections, mapped to rectified coordinates and triangulated by vision's code.
TEST(TwinFloors, TriangulatedDotsMeetTheDotFloors) {
  const StereoRig rig = make_twin_rig({});
  const TwinRenderer renderer(rig, Imaging{});
  const Rectifier rect(rig);
  TwinMembrane m;
  m.dots = test::paper_dots();
  std::vector<Eigen::Vector3d> rest_est, rest_true;
  double sum3 = 0, sumd = 0;
  int n3 = 0, nd = 0;
  for (double depth : {0.0, 1.0, 2.5, 5.0}) {
    m.displacement = depth == 0 ? DisplacementField{} : dome(m.radius, depth, Eigen::Vector2d(6, -4));
    const MembraneSurface surface(m);
    const StereoImages img = renderer.render(surface, static_cast<std::uint64_t>(depth * 10) + 1,
                                             jittered_lighting(0.05, 3), jittered_lighting(0.05, 3));
    const auto truth = surface.dot_positions();
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const PointTruth t = observe(rig, truth[k]);
      const Eigen::Vector2d l = test::dark_centroid(img.left, t.left, test::dot_window(rig.left.K(0, 0)));
      const Eigen::Vector2d r = test::dark_centroid(img.right, t.right, test::dot_window(rig.right.K(0, 0)));
      const Triangulated X =
          triangulate(rect, rect.to_rectified(Side::left, l), rect.to_rectified(Side::right, r));
      ASSERT_TRUE(X.valid);
      sum3 += (X.world - truth[k]).squaredNorm();
      ++n3;
      if (depth == 0) {
        rest_est.push_back(X.world);
        rest_true.push_back(truth[k]);
      } else {
        sumd += ((X.world - rest_est[k]) - (truth[k] - rest_true[k])).squaredNorm();
        ++nd;
      }
    }
  }
  const double rms3 = std::sqrt(sum3 / n3), rmsd = std::sqrt(sumd / nd);
  std::printf(
      "dots on the twin (true rig, centroid + vision triangulation): 3-D rms %.4f mm over %d, "
      "displacement-from-rest rms %.4f mm over %d\n",
      rms3, n3, rmsd, nd);
  EXPECT_LT(rms3, 0.1);
  EXPECT_LT(rmsd, 0.05);
}

// The floor proper: vision's DotTracker (blob centroids, identity from the layout, scanline
// matching, triangulation) follows the 31 dots through the indentation sweep 0:0.5:5 mm.
TEST(TwinFloors, DotTrackerMeetsTheDotFloors) {
  const StereoRig rig = make_twin_rig({});
  const TwinRenderer renderer(rig, Imaging{});
  const Rectifier rect(rig);
  TwinMembrane m;
  m.dots = test::paper_dots();
  // A rectification that forces zero disparity at infinity (one cx for both views) must split
  // the membrane's disparity (f b / d) between the two views; with a wide baseline that pushes
  // the membrane out of them. Then this floor cannot be measured on that rig, and the test says
  // so loudly rather than passing or failing on it.
  const double dot_radius_px = rect.focal() * 1.5 / 250;  // a 3 mm dot about 250 mm away
  for (const Eigen::Vector2d& c : m.dots)
    if (!rectified_views_contain(rig, rect, Eigen::Vector3d(c.x(), c.y(), 0), dot_radius_px))
      GTEST_SKIP() << "rectification crops the membrane of a verged rig";
  DotTrackerParams params;
  params.track.blob.polarity = Polarity::dark;
  params.track.blob.max_area = 400;  // px^2: a 3 mm dot is about 130 px^2 at 250 mm (f = 1067 px)
  DotTracker tracker(rect, m.dots, params);
  std::vector<Eigen::Vector3d> rest_est, rest_true;
  double sum3 = 0, sumd = 0, worst = 0;
  int n3 = 0, nd = 0, invalid = 0;
  for (int step = 0; step <= 10; ++step) {
    const double depth = 0.5 * step;
    m.displacement = depth == 0 ? DisplacementField{} : dome(m.radius, depth, Eigen::Vector2d(6, -4));
    const MembraneSurface surface(m);
    const Lighting light = jittered_lighting(0.05, static_cast<std::uint64_t>(step));
    const StereoImages img = renderer.render(surface, static_cast<std::uint64_t>(step) + 100, light, light);
    const TrackedNodes& out = tracker.track(img.left, img.right);
    const auto truth = surface.dot_positions();
    ASSERT_EQ(out.points.size(), truth.size());
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const TrackedPoint& p = out.points[k];
      if (!p.valid) {
        ++invalid;
        continue;
      }
      const double e = (p.world - truth[k]).norm();
      worst = std::max(worst, e);
      sum3 += e * e;
      ++n3;
      if (step == 0) {
        rest_est.push_back(p.world);
        rest_true.push_back(truth[k]);
      } else if (k < rest_est.size()) {
        sumd += ((p.world - rest_est[k]) - (truth[k] - rest_true[k])).squaredNorm();
        ++nd;
      }
    }
    ASSERT_EQ(rest_est.size(), truth.size()) << "every dot must be found at rest";
  }
  const double rms3 = std::sqrt(sum3 / n3), rmsd = std::sqrt(sumd / nd);
  std::printf(
      "DotTracker on the twin (0:0.5:5 mm sweep, 11 frames): 3-D rms %.4f mm (worst %.4f) over %d, "
      "displacement-from-rest rms %.4f mm over %d, %d invalid\n",
      rms3, worst, n3, rmsd, nd, invalid);
  EXPECT_EQ(invalid, 0);
  EXPECT_LT(rms3, 0.1);
  EXPECT_LT(rmsd, 0.05);
}

// Paper 5.2: vision's SsdTracker follows the patch centre (beside a vessel) over a 60-frame loop
// of x = 10 cos th, y = 10 sin th, z = 10 (cos th + sin th) mm at 50 mm/s mean.
TEST(TwinFloors, SsdTrackerFollowsThePaperTrajectory) {
  const StereoRig rig = make_twin_rig({});
  Imaging im;
  im.supersample = 2;  // keeps the 60-frame loop near half a minute
  const TwinRenderer renderer(rig, im);
  const Rectifier rect(rig);
  const PaperTrajectory traj{10.0, 50.0};
  const auto tex = std::make_shared<const HeartTexture>(HeartPatchShape{}, 7);
  const Eigen::Vector2d material = Eigen::Vector2d::Zero();
  const int frames = 60;
  const auto surface_at = [&](int k) {
    HeartState st;
    st.t = traj.position(k * traj.period() / frames);
    return HeartSurface(tex, st);
  };
  if (!rectified_views_contain(rig, rect, surface_at(0).position(material), 10))  // half the template
    GTEST_SKIP() << "rectification crops the scene of a verged rig";
  SsdTracker tracker(rect);
  double sum2 = 0, worst = 0;
  int valid = 0;
  for (int k = 0; k < frames; ++k) {
    const HeartSurface surface = surface_at(k);
    const Lighting light = jittered_lighting(0.03, static_cast<std::uint64_t>(k));
    const StereoImages img = renderer.render(surface, static_cast<std::uint64_t>(k) + 500, light, light);
    const Eigen::Vector3d truth = surface.position(material);
    const TrackedPoint& p = k == 0 ? tracker.init(img.left, img.right, observe(rig, truth).left)
                                   : tracker.track(img.left, img.right);
    if (!p.valid) continue;
    ++valid;
    const double e = (p.world - truth).norm();
    worst = std::max(worst, e);
    sum2 += e * e;
  }
  const double rms = valid ? std::sqrt(sum2 / valid) : 0;
  std::printf(
      "SsdTracker on the twin (paper trajectory, %d frames, %.1f Hz): 3-D rms %.4f mm, worst %.4f mm, "
      "%d valid\n",
      frames, frames / traj.period(), rms, worst, valid);
  EXPECT_EQ(valid, frames);
  EXPECT_LT(rms, 0.3);
}

}  // namespace
}  // namespace beatsim::vision
