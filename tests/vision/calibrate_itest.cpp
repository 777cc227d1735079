// tests/vision/calibrate_itest.cpp: stereo calibration on Bouguet's real chessboard pairs, compared
// with OpenCV's own stereo_calib sample on the same images; rectified rows; circle grids.
#include "vision/calibrate.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <limits>

#include "tests/support/test_support.hpp"
#include "vision/rectify.hpp"

namespace beatsim::vision {
namespace {

std::vector<std::string> bouguet(const std::string& side) {
  std::vector<std::string> files;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof name, "%s%02d.jpg", side.c_str(), i);
    files.push_back((test::data_dir() / "opencv_bouguet_stereo_chessboard" / name).string());
  }
  return files;
}

// OpenCV's samples/cpp/stereo_calib.cpp, its procedure and flags, as the reference to beat.
struct SampleResult {
  double rms = 0, epipolar = 0, baseline = 0;
};
SampleResult opencv_stereo_calib_sample(const std::vector<std::string>& lf,
                                        const std::vector<std::string>& rf, double square) {
  std::vector<std::vector<cv::Point2f>> pl, pr;
  cv::Size size;
  for (size_t i = 0; i < lf.size(); ++i) {
    std::vector<cv::Point2f> c[2];
    const cv::Mat img[2] = {cv::imread(lf[i], cv::IMREAD_GRAYSCALE), cv::imread(rf[i], cv::IMREAD_GRAYSCALE)};
    size = img[0].size();
    bool ok = true;
    for (int k = 0; k < 2; ++k) {
      ok = ok && cv::findChessboardCorners(img[k], cv::Size(9, 6), c[k],
                                           cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok)
        cv::cornerSubPix(img[k], c[k], cv::Size(11, 11), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
    }
    if (ok) pl.push_back(c[0]), pr.push_back(c[1]);
  }
  std::vector<cv::Point3f> one;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c)
      one.emplace_back(static_cast<float>(c * square), static_cast<float>(r * square), 0.f);
  std::vector<std::vector<cv::Point3f>> obj(pl.size(), one);
  cv::Mat K1 = cv::initCameraMatrix2D(obj, pl, size, 0), K2 = cv::initCameraMatrix2D(obj, pr, size, 0);
  cv::Mat D1, D2, R, T, E, F;
  SampleResult s;
  s.rms = cv::stereoCalibrate(obj, pl, pr, K1, D1, K2, D2, size, R, T, E, F,
                              cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST +
                                  cv::CALIB_USE_INTRINSIC_GUESS + cv::CALIB_SAME_FOCAL_LENGTH +
                                  cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 + cv::CALIB_FIX_K4 +
                                  cv::CALIB_FIX_K5,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  double err = 0;
  int n = 0;
  for (size_t v = 0; v < pl.size(); ++v) {
    std::vector<cv::Point2f> a, b;
    std::vector<cv::Vec3f> la, lb;
    cv::undistortPoints(pl[v], a, K1, D1, cv::Mat(), K1);
    cv::undistortPoints(pr[v], b, K2, D2, cv::Mat(), K2);
    cv::computeCorrespondEpilines(a, 1, F, la);
    cv::computeCorrespondEpilines(b, 2, F, lb);
    for (size_t j = 0; j < a.size(); ++j, ++n)
      err += static_cast<double>(std::abs(a[j].x * lb[j][0] + a[j].y * lb[j][1] + lb[j][2]) +
                                 std::abs(b[j].x * la[j][0] + b[j].y * la[j][1] + la[j][2]));
  }
  s.epipolar = err / n;
  s.baseline = cv::norm(T);
  return s;
}

TEST(Calibrate, BouguetPairsAtLeastAsGoodAsOpenCVSample) {
  BEATSIM_REQUIRE_DATA("opencv_bouguet_stereo_chessboard");
  const auto lf = bouguet("left"), rf = bouguet("right");
  const CalibrationResult res = calibrate_stereo(lf, rf, BoardSpec::parse("9x6", 30));
  const SampleResult sample = opencv_stereo_calib_sample(lf, rf, 30);
  std::printf(
      "beatsim: views %d/13, mono RMS %.4f / %.4f px, stereo RMS %.4f px, epipolar %.4f px, "
      "baseline %.3f mm\nOpenCV stereo_calib sample: RMS %.4f px, epipolar %.4f px, baseline %.3f mm\n"
      "Bouguet: 99.802 mm\n",
      res.views_used, res.rms_left, res.rms_right, res.rms_stereo, res.epipolar_mean, res.rig.baseline(),
      sample.rms, sample.epipolar, sample.baseline);
  std::printf(
      "  view: mono RMS left / right; held out epipolar, reprojection: intrinsics fixed | joint (px)\n");
  for (const ViewReport& v : res.views)
    std::printf("  %s: %.3f / %.3f%s; %.4f %.4f | %.4f %.4f\n", v.left.c_str(), v.error_left, v.error_right,
                v.dropped ? " dropped" : "", v.fixed.epipolar, v.fixed.reprojection, v.joint.epipolar,
                v.joint.reprojection);
  std::printf("held out, mean: fixed %.4f / %.4f px, joint %.4f / %.4f px -> %s\n",
              res.held_out_fixed.epipolar, res.held_out_fixed.reprojection, res.held_out_joint.epipolar,
              res.held_out_joint.reprojection, res.joint ? "joint kept" : "intrinsics fixed");
  EXPECT_GE(res.views_used, 10);
  // Every used view has its held-out figures, and they are honest (positive, finite).
  for (const ViewReport& v : res.views)
    if (v.detected && !v.dropped) {
      EXPECT_GT(v.fixed.epipolar, 0) << v.left;
      EXPECT_GT(v.fixed.reprojection, 0) << v.left;
      EXPECT_TRUE(std::isfinite(v.joint.epipolar)) << v.left;
    }
  // The choice follows the held-out figures.
  EXPECT_EQ(res.joint, res.held_out_joint.epipolar < res.held_out_fixed.epipolar &&
                           res.held_out_joint.reprojection < res.held_out_fixed.reprojection);
  EXPECT_LE(res.rms_stereo, sample.rms);
  EXPECT_LE(res.epipolar_mean, sample.epipolar);
  // Bouguet's published T = (-99.80198, 1.12443, 0.05041) +- (0.142, 0.114, 0.498) mm.
  EXPECT_NEAR(res.rig.baseline(), 99.80, 0.15);
  EXPECT_NEAR(res.rig.T.x(), -99.80, 1.0);
  for (const ViewReport& v : res.views) EXPECT_TRUE(v.detected) << v.left;

  // Like for like: with no view dropped we still beat the sample's flags on the same 13 pairs.
  CalibrationOptions keep_all;
  keep_all.outlier_factor = std::numeric_limits<double>::infinity();
  const CalibrationResult all = calibrate_stereo(lf, rf, BoardSpec::parse("9x6", 30), keep_all);
  std::printf("beatsim, all 13 views kept: stereo RMS %.4f px, epipolar %.4f px, baseline %.3f mm\n",
              all.rms_stereo, all.epipolar_mean, all.rig.baseline());
  EXPECT_EQ(all.views_used, 13);
  EXPECT_LE(all.epipolar_mean, sample.epipolar);
  EXPECT_NEAR(all.rig.baseline(), 99.80, 1.0);

  // Rectified corresponding corners lie on the same row: <= 0.5 px on average.
  const Rectifier rect(res.rig);
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < lf.size(); ++i) {
    const auto cl = detect_board(cv::imread(lf[i], cv::IMREAD_GRAYSCALE), BoardSpec::parse("9x6", 30));
    const auto cr = detect_board(cv::imread(rf[i], cv::IMREAD_GRAYSCALE), BoardSpec::parse("9x6", 30));
    ASSERT_EQ(cl.size(), cr.size());
    for (size_t j = 0; j < cl.size(); ++j, ++n)
      sum += std::abs(rect.to_rectified(Side::left, {cl[j].x, cl[j].y}).y() -
                      rect.to_rectified(Side::right, {cr[j].x, cr[j].y}).y());
  }
  std::printf("rectified row difference of corresponding corners: mean %.4f px over %d corners\n", sum / n,
              n);
  EXPECT_LE(sum / n, 0.5);

  // The remapped images agree: corners found in the rectified images share rows too.
  cv::Mat rl, rr;
  rect.rectify(Side::left, cv::imread(lf[0], cv::IMREAD_GRAYSCALE), rl);
  rect.rectify(Side::right, cv::imread(rf[0], cv::IMREAD_GRAYSCALE), rr);
  const auto ql = detect_board(rl, BoardSpec::parse("9x6", 30)),
             qr = detect_board(rr, BoardSpec::parse("9x6", 30));
  ASSERT_EQ(ql.size(), 54u);
  ASSERT_EQ(qr.size(), 54u);
  double rows = 0;
  for (size_t j = 0; j < ql.size(); ++j) rows += static_cast<double>(std::abs(ql[j].y - qr[j].y));
  EXPECT_LE(rows / 54, 0.5);
}

// calibrate --model: the rational and thin-prism models give their 8 and 12 coefficients and still
// Bouguet's baseline; a misspelt model is named.
TEST(Calibrate, RationalAndThinPrismModels) {
  BEATSIM_REQUIRE_DATA("opencv_bouguet_stereo_chessboard");
  CalibrationOptions opt;
  opt.leave_one_out = false;  // the held-out check is tested above; here only the models
  for (const auto& [name, n] : {std::pair<std::string, long>{"rational", 8}, {"thin-prism", 12}}) {
    opt.model = parse_distortion_model(name);
    const CalibrationResult res =
        calibrate_stereo(bouguet("left"), bouguet("right"), BoardSpec::parse("9x6", 30), opt);
    std::printf("%s model: %ld / %ld coefficients, stereo RMS %.4f px, epipolar %.4f px, baseline %.3f mm\n",
                name.c_str(), static_cast<long>(res.rig.left.D.size()),
                static_cast<long>(res.rig.right.D.size()), res.rms_stereo, res.epipolar_mean,
                res.rig.baseline());
    EXPECT_EQ(res.rig.left.D.size(), n);
    EXPECT_EQ(res.rig.right.D.size(), n);
    EXPECT_NEAR(res.rig.baseline(), 99.80, 0.15) << name;
    EXPECT_TRUE(std::isnan(res.held_out_fixed.epipolar)) << "no check was run: null, not 0";
  }
  try {
    parse_distortion_model("fisheye");
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("'fisheye'"), std::string::npos) << e.what();
  }
}

TEST(Calibrate, TooFewViewsIsAClearError) {
  BEATSIM_REQUIRE_DATA("opencv_bouguet_stereo_chessboard");
  auto lf = bouguet("left"), rf = bouguet("right");
  lf.resize(3);
  rf.resize(3);
  try {
    calibrate_stereo(lf, rf, BoardSpec::parse("9x6", 30));
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("only 3 valid views"), std::string::npos) << e.what();
  }
  // A board that is not in the images: every view fails detection.
  EXPECT_THROW(calibrate_stereo(bouguet("left"), bouguet("right"), BoardSpec::parse("7x7", 30)),
               CalibrationError);
  EXPECT_THROW(BoardSpec::parse("9by6", 30), CalibrationError);
  EXPECT_THROW(BoardSpec::parse("9x6", -1), CalibrationError);
}

TEST(Calibrate, UnreadableImageIsNamed) {
  BEATSIM_REQUIRE_DATA("opencv_bouguet_stereo_chessboard");
  const auto dir = test::scratch_dir("calib_truncated");
  auto lf = bouguet("left"), rf = bouguet("right");
  // A truncated JPEG: the first 2 kB of a real one.
  {
    std::ifstream in(lf[4], std::ios::binary);
    std::vector<char> bytes(2048);
    in.read(bytes.data(), 2048);
    std::ofstream((dir / "cut.jpg").string(), std::ios::binary).write(bytes.data(), 2048);
  }
  lf[4] = (dir / "cut.jpg").string();
  try {
    const CalibrationResult res = calibrate_stereo(lf, rf, BoardSpec::parse("9x6", 30));
    // Some decoders return a partial image: then the view must at least be listed as failed.
    EXPECT_FALSE(res.views[4].detected);
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.jpg"), std::string::npos) << e.what();
  }
}

// The ViSP grid photos: the circle-grid path detects all 36 dots; a mono calibration at the nominal
// 30 mm gives a plausible focal length (SOURCES.md local check: fx ~ 550, rms 0.26 px).
TEST(Calibrate, CirclesGridDetectsAllViSPDots) {
  BEATSIM_REQUIRE_DATA("visp_grid36_dot_calibration");
  const BoardSpec board = BoardSpec::parse("circles6x6", 30);
  ASSERT_EQ(board.kind, BoardSpec::Kind::circles);
  std::vector<std::string> files;
  for (int i = 1; i <= 4; ++i) {
    const auto file =
        test::data_dir() / "visp_grid36_dot_calibration" / ("grid36-0" + std::to_string(i) + ".pgm");
    EXPECT_EQ(detect_board(cv::imread(file.string(), cv::IMREAD_GRAYSCALE), board).size(), 36u) << file;
    files.push_back(file.string());
  }
  CalibrationOptions opt;
  opt.min_views = 4;
  const MonoCalibration mono = calibrate_camera(files, board, opt);
  std::printf("ViSP grid36, 4 views at 30 mm: fx %.1f fy %.1f, RMS %.3f px\n", mono.camera.K(0, 0),
              mono.camera.K(1, 1), mono.rms);
  // One camera only: the held-out epipolar error does not exist (null); the held-out reprojection does.
  ASSERT_EQ(mono.held_out.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    std::printf("  %s: held out reprojection %.4f px, epipolar null (one camera)\n", files[v].c_str(),
                mono.held_out[v]);
    EXPECT_GT(mono.held_out[v], mono.view_errors[v]) << "a view predicted without itself fits worse";
  }
  EXPECT_TRUE(mono.failed.empty());
  EXPECT_LT(mono.rms, 0.5);
  EXPECT_NEAR(mono.camera.K(0, 0), 550, 50);
  opt.min_views = 5;
  EXPECT_THROW(calibrate_camera(files, board, opt), CalibrationError);
}

}  // namespace
}  // namespace beatsim::vision
