// The twin's images: dots land where the ground truth says, chessboards are detectable, noise
// and lighting do what is asked, bad parameters are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/vision/twin/test_util.hpp"
#include "vision/twin/camera.hpp"
#include "vision/twin/chessboard.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"
#include "vision/twin/rig.hpp"

namespace beatsim::vision {
namespace {

// A smooth dome-shaped field, unrelated to any estimator: w = -4 (1 - r^2/a^2)^2 with a slight
// in-plane swirl.
DisplacementField test_field(double a) {
  return [a](double x, double y) {
    const double q = 1 - (x * x + y * y) / (a * a);
    return Eigen::Vector3d(-0.3 * y / a * q, 0.3 * x / a * q, -4 * q * q);
  };
}

TEST(TwinRender, DotCentroidsLandOnTheirProjectedCentres) {
  const StereoRig rig = make_twin_rig({});
  Imaging im;
  im.noise_sigma = 0;
  im.blur_sigma = 0.5;
  const TwinRenderer renderer(rig, im);
  for (bool deformed : {false, true}) {
    TwinMembrane m;
    m.dots = test::paper_dots();
    ASSERT_EQ(m.dots.size(), 31u);
    if (deformed) m.displacement = test_field(m.radius);
    const MembraneSurface surface(m);
    const StereoImages img = renderer.render(surface, 1);
    double worst = 0, sum2 = 0;
    for (const Eigen::Vector3d& X : surface.dot_positions()) {
      const PointTruth t = observe(rig, X);
      ASSERT_TRUE(t.in_left && t.in_right);
      for (const auto& [image, px] : {std::pair{img.left, t.left}, std::pair{img.right, t.right}}) {
        const double e = (test::dark_centroid(image, px, test::dot_window(rig.left.K(0, 0))) - px).norm();
        worst = std::max(worst, e);
        sum2 += e * e;
      }
    }
    const double rms = std::sqrt(sum2 / 62);
    std::printf("%s membrane: dot centroid vs projected centre: rms %.4f px, worst %.4f px\n",
                deformed ? "deformed" : "flat", rms, worst);
    EXPECT_LT(worst, 0.1) << (deformed ? "deformed" : "flat");
    EXPECT_LT(rms, 0.05) << (deformed ? "deformed" : "flat");
    if (deformed) {
      // The field moves the centre dot 4 mm away from the cameras, mostly along the line of
      // sight: a few pixels in the image (so the check above was not on a flat membrane).
      const PointTruth rest = observe(rig, Eigen::Vector3d::Zero());
      const PointTruth now = observe(rig, surface.dot_positions()[15]);
      EXPECT_GT((now.left - rest.left).norm(), 2);
    }
  }
}

TEST(TwinRender, ChessboardIsDetectedAtEveryPose) {
  const StereoRig rig = make_twin_rig({});
  const TwinRenderer renderer(rig, Imaging{});
  const auto poses = chessboard_poses(rig, TwinChessboard{}, 4, 11);  // 16 more in the floor test
  ASSERT_EQ(poses.size(), 4u);
  double sum2 = 0;
  int n = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const ChessboardSurface board(poses[k]);
    const StereoImages img = renderer.render(board, k);
    for (bool right : {false, true}) {
      std::vector<cv::Point2f> found;
      const cv::Mat& image = right ? img.right : img.left;
      ASSERT_TRUE(cv::findChessboardCorners(image, cv::Size(9, 6), found))
          << "pose " << k << " right " << right;
      cv::cornerSubPix(image, found, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      // OpenCV's corner order depends on the view; match each true corner to its nearest find
      // (corners are about 40 px apart, errors a fraction of a pixel).
      const auto truth = board.corners();
      double total = 0;
      for (const Eigen::Vector3d& X : truth) {
        const PointTruth t = observe(rig, X);
        const Eigen::Vector2d px = right ? t.right : t.left;
        double best = 1e9;
        for (const cv::Point2d p : found) best = std::min(best, std::hypot(p.x - px.x(), p.y - px.y()));
        total += best;
      }
      const double mean = total / static_cast<double>(truth.size());
      EXPECT_LT(mean, 0.15) << "pose " << k;
      sum2 += mean * mean;
      ++n;
    }
  }
  std::printf("mean corner error (cornerSubPix vs truth) rms over views: %.4f px\n", std::sqrt(sum2 / n));
}

// A flat, dot-free membrane fills the image centre with one grey level.
struct FlatScene {
  StereoRig rig = make_twin_rig({});
  TwinMembrane m;
  cv::Rect centre{220, 160, 200, 160};
};

TEST(TwinRender, NoiseHasTheRequestedSpread) {
  FlatScene f;
  const MembraneSurface surface(f.m);
  for (double sigma : {0.0, 2.0, 6.0}) {
    Imaging im;
    im.supersample = 1;
    im.noise_sigma = sigma;
    const TwinRenderer r(f.rig, im);
    cv::Mat a, b;
    r.render(surface, 1).left(f.centre).convertTo(a, CV_64F);
    r.render(surface, 2).left(f.centre).convertTo(b, CV_64F);
    cv::Scalar mean, sd;
    cv::meanStdDev(a - b, mean, sd);
    // Difference of two independent frames: sigma sqrt(2), plus rounding (1/12 each).
    const double expected = std::sqrt(2 * sigma * sigma + 2.0 / 12);
    if (sigma == 0)
      EXPECT_EQ(cv::norm(a - b, cv::NORM_INF), 0);
    else
      EXPECT_NEAR(sd[0], expected, 0.08 * expected) << sigma;
  }
}

TEST(TwinRender, LightingGainOffsetAndGradientChangeTheImageAsAsked) {
  FlatScene f;
  const MembraneSurface surface(f.m);
  Imaging im;
  im.supersample = 1;
  im.noise_sigma = 0;
  const TwinRenderer r(f.rig, im);
  const auto mean_of = [&](const Lighting& l, cv::Rect roi) {
    return cv::mean(r.render(surface, 1, l, l).left(roi))[0];
  };
  const double base = mean_of({}, f.centre);
  ASSERT_GT(base, 100);
  Lighting gain;
  gain.gain = 0.8;
  EXPECT_NEAR(mean_of(gain, f.centre), 0.8 * base, 1.0);
  Lighting offset;
  offset.offset = -25;
  EXPECT_NEAR(mean_of(offset, f.centre), base - 25, 1.0);
  // A gradient of 60 grey levels across the width: two strips 100 px apart differ by about
  // 60 * 100 / 640 more than they do without it.
  Lighting grad;
  grad.gradient_x = 60;
  const cv::Rect l(250, 200, 20, 80), rr(350, 200, 20, 80);
  const double plain = mean_of({}, rr) - mean_of({}, l);
  EXPECT_NEAR(mean_of(grad, rr) - mean_of(grad, l) - plain, 60.0 * 100 / 640, 1.0);
  // Jittered lighting is reproducible and differs between seeds.
  const Lighting j1 = jittered_lighting(0.1, 5), j2 = jittered_lighting(0.1, 5),
                 j3 = jittered_lighting(0.1, 6);
  EXPECT_EQ(j1.gain, j2.gain);
  EXPECT_NE(j1.gain, j3.gain);
  EXPECT_LE(std::abs(j1.gain - 1), 0.1);
}

TEST(TwinRender, BlurSoftensEdges) {
  const StereoRig rig = make_twin_rig({});
  TwinMembrane m;
  m.dots = test::paper_dots();
  const MembraneSurface surface(m);
  double grad[2];
  for (int k = 0; k < 2; ++k) {
    Imaging im;
    im.noise_sigma = 0;
    im.supersample = 2;
    im.blur_sigma = k == 0 ? 0.0 : 1.5;
    cv::Mat img = TwinRenderer(rig, im).render(surface, 1).left, gx;
    cv::Sobel(img, gx, CV_32F, 1, 0);
    double mx;
    cv::minMaxLoc(cv::abs(gx), nullptr, &mx);
    grad[k] = mx;
  }
  EXPECT_LT(grad[1], 0.7 * grad[0]);
}

TEST(TwinHeart, TextureHasDetailForCorrelationEverywhereOnThePatch) {
  const HeartTexture tex(HeartPatchShape{}, 7);
  // Std of albedo over 4 x 4 mm windows (about 17 px at 250 mm: a 20 x 20 SSD template).
  int poor = 0, windows = 0;
  for (double y = -20; y <= 20; y += 5)
    for (double x = -30; x <= 30; x += 5) {
      double s = 0, s2 = 0;
      int n = 0;
      for (double v = -2; v < 2; v += 0.25)
        for (double u = -2; u < 2; u += 0.25) {
          const double a = tex.albedo(Eigen::Vector2d(x + u, y + v));
          s += a;
          s2 += a * a;
          ++n;
        }
      const double sd = std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
      poor += sd < 0.03;
      ++windows;
    }
  EXPECT_EQ(poor, 0) << "of " << windows << " windows";
  // A vessel crosses the centre region: some albedo there is well below the foam's.
  double darkest = 1;
  for (double x = -5; x <= 5; x += 0.1)
    for (double y = -6; y <= 2; y += 0.1)
      darkest = std::min(darkest, static_cast<double>(tex.albedo(Eigen::Vector2d(x, y))));
  EXPECT_LT(darkest, 0.3);
}

TEST(TwinHeart, PaperTrajectoryHasTheRequestedMeanSpeedAndCloses) {
  const PaperTrajectory traj{10.0, 50.0};
  const double T = traj.period();
  double length = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) length += (traj.position((i + 1) * T / n) - traj.position(i * T / n)).norm();
  EXPECT_NEAR(length / T, 50.0, 0.05);
  EXPECT_LT((traj.position(T) - traj.position(0)).norm(), 1e-9);
  EXPECT_NEAR(traj.position(0).z(), 10.0, 1e-12);  // z = 10 (cos 0 + sin 0)
}

TEST(TwinHeart, BeatingMotionHasTheHeartAndBreathingRates) {
  const HeartPatchShape shape;
  const BeatingMotion beat;
  // The patch centre over 20 s at 100 Hz: its height has the 1.2 Hz beat and the 0.25 Hz breath.
  std::vector<double> z;
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 2000; ++i) {
    const HeartState st = beat.state(shape, i * 0.01);
    const Eigen::Vector3d p = st.R * (Eigen::Vector3d(0, 0, shape.dome_height) + st.deformation(0, 0)) + st.t;
    z.push_back(p.z());
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  EXPECT_GT(hi - lo, 6.0);  // "surface motion of up to about 10 mm"
  EXPECT_LT(hi - lo, 14.0);
  // Spectral power (a plain DFT at a few frequencies): the beat and breath dominate off-rates.
  const auto power = [&](double f) {
    double c = 0, s = 0;
    for (std::size_t i = 0; i < z.size(); ++i) {
      c += z[i] * std::cos(2 * std::numbers::pi * f * 0.01 * static_cast<double>(i));
      s += z[i] * std::sin(2 * std::numbers::pi * f * 0.01 * static_cast<double>(i));
    }
    return c * c + s * s;
  };
  EXPECT_GT(power(1.2), 20 * power(0.8));
  EXPECT_GT(power(0.25), 20 * power(0.8));
  EXPECT_GT(power(2.4), 20 * power(3.0));  // the second harmonic of the beat
}

TEST(TwinHeart, PatchRendersWhereItsPointsProject) {
  const StereoRig rig = make_twin_rig({});
  Imaging im;
  im.noise_sigma = 0;
  im.supersample = 2;
  const TwinRenderer r(rig, im);
  auto tex = std::make_shared<const HeartTexture>(HeartPatchShape{}, 3);
  HeartState st;
  st.t = Eigen::Vector3d(5, -3, 8);
  const HeartSurface surface(tex, st);
  const StereoImages img = r.render(surface, 1);
  // Off the patch the background is dark; at the projection of the patch centre it is foam.
  const PointTruth c = observe(rig, surface.position(Eigen::Vector2d::Zero()));
  ASSERT_TRUE(c.in_left && c.in_right);
  const double centre = cv::mean(
      img.left(cv::Rect(static_cast<int>(c.left.x()) - 10, static_cast<int>(c.left.y()) - 10, 20, 20)))[0];
  EXPECT_GT(centre, 80);
  EXPECT_LT(cv::mean(img.left(cv::Rect(0, 0, 20, 20)))[0], 60);
}

TEST(TwinErrors, BadParametersAreRefusedWithTheFieldNamed) {
  const StereoRig rig = make_twin_rig({});
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Imaging im;
  im.supersample = 0;
  EXPECT_NE(message([&] { TwinRenderer(rig, im); }).find("supersample"), std::string::npos);
  im = {};
  im.noise_sigma = -1;
  EXPECT_NE(message([&] { TwinRenderer(rig, im); }).find("noise_sigma"), std::string::npos);
  im = {};
  im.blur_sigma = std::nan("");
  EXPECT_NE(message([&] { TwinRenderer(rig, im); }).find("blur_sigma"), std::string::npos);
  Lighting l;
  l.gain = 0;
  EXPECT_NE(message([&] { validate_lighting(l); }).find("gain"), std::string::npos);
  EXPECT_THROW(jittered_lighting(-0.1, 1), std::invalid_argument);

  TwinMembrane m;
  m.dots = {Eigen::Vector2d(38, 0)};  // pokes out of the disc
  EXPECT_NE(message([&] { MembraneSurface s(m); }).find("dot 0"), std::string::npos);
  m.dots = {Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 0)};  // overlapping 3 mm dots
  EXPECT_NE(message([&] { MembraneSurface s(m); }).find("overlaps"), std::string::npos);
  m.dots = {};
  m.displacement = [](double x, double) { return Eigen::Vector3d(0, 0, x > 10 ? std::nan("") : 0.0); };
  EXPECT_NE(message([&] { MembraneSurface s(m); }).find("displacement"), std::string::npos);
  m = {};
  m.dot_diameter = 0;
  EXPECT_THROW(MembraneSurface s(m), std::invalid_argument);

  TwinChessboard b;
  b.square = 40;  // a 400 mm board cannot fit the views
  EXPECT_NE(message([&] { chessboard_poses(rig, b, 3, 1); }).find("too few poses"), std::string::npos);
  b = {};
  b.R(0, 0) = 2;
  EXPECT_THROW(ChessboardSurface s(b), std::invalid_argument);
  HeartState st;
  st.t.x() = std::nan("");
  EXPECT_THROW(HeartSurface(std::make_shared<const HeartTexture>(HeartPatchShape{}), st),
               std::invalid_argument);
  HeartPatchShape shape;
  shape.length = -3;
  EXPECT_THROW(HeartTexture t(shape), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::vision
