// tests/vision/cli_itest.cpp: beatsim rig / calibrate / track end to end, and their bad input.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <Eigen/SVD>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>
#include <sstream>

#include "tests/support/run_command.hpp"
#include "tests/support/test_support.hpp"
#include "tests/vision/render_dots.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"
#include "vision/rig_import.hpp"
#include "vision/ssd_tracker.hpp"

namespace beatsim::vision {
namespace {

using test::run_beatsim;

std::vector<std::vector<double>> read_csv(const std::filesystem::path& file, std::string& header) {
  std::ifstream in(file);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// The built-in membrane scene's 31 dots: x in {0, +-15, +-30}, y in {0, +-10, ..., +-30}, inside r = 39.
std::vector<Eigen::Vector2d> membrane_dots() {
  std::vector<Eigen::Vector2d> d;
  for (int j = 3; j >= -3; --j)
    for (int i = -2; i <= 2; ++i)
      if (std::hypot(15.0 * i, 10.0 * j) < 39) d.emplace_back(15.0 * i, 10.0 * j);
  return d;
}

TEST(Cli, TrackDotsWritesNodeIdsAndWorldMillimetres) {
  const auto dir = test::scratch_dir("cli_dots");
  const StereoRig rig = test_render::membrane_rig();
  write_rig(rig, dir / "rig.yaml");
  const auto dots = membrane_dots();
  ASSERT_EQ(dots.size(), 31u);
  std::mt19937 rng(3);
  std::vector<std::vector<Eigen::Vector3d>> truth;
  for (int k = 0; k < 4; ++k) {
    truth.push_back(test_render::deformed(dots, 1.5 * k));
    const auto [l, r] = test_render::render_pair(rig, truth.back(), 1.5, 1.0, rng);
    char name[64];
    std::snprintf(name, sizeof name, "left_%04d.png", k);
    cv::imwrite((dir / name).string(), l);
    std::snprintf(name, sizeof name, "right_%04d.png", k);
    cv::imwrite((dir / name).string(), r);
  }
  const auto res = run_beatsim(
      "track dots --rig '" + (dir / "rig.yaml").string() + "' --left '" + (dir / "left_%04d.png").string() +
      "' --right '" + (dir / "right_%04d.png").string() + "' -o '" + (dir / "tracks.csv").string() + "'");
  ASSERT_EQ(res.exit_code, 0) << res.err;
  std::string header;
  const auto rows = read_csv(dir / "tracks.csv", header);
  EXPECT_EQ(header, "frame,node,x,y,z,valid");
  ASSERT_EQ(rows.size(), 4u * 31u);
  std::set<int> nodes;
  double worst = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    ASSERT_EQ(row.size(), 6u);
    EXPECT_EQ(row[0], static_cast<double>(r / 31));
    nodes.insert(static_cast<int>(row[1]));
    EXPECT_EQ(row[5], 1.0) << "row " << r;
    const Eigen::Vector3d p(row[2], row[3], row[4]);
    worst = std::max(worst, (p - truth[r / 31][r % 31]).norm());
  }
  EXPECT_EQ(nodes.size(), 31u);  // distinct mesh node ids
  EXPECT_LT(worst, 0.3);
}

TEST(Cli, TrackBadInputIsExitTwoWithAReason) {
  const auto dir = test::scratch_dir("cli_bad");
  const StereoRig rig = test_render::membrane_rig();
  write_rig(rig, dir / "rig.yaml");
  const cv::Mat img(480, 640, CV_8U, cv::Scalar(40));
  for (int k : {0, 1, 3}) {  // frame 2 missing
    cv::imwrite((dir / ("l_000" + std::to_string(k) + ".png")).string(), img);
    cv::imwrite((dir / ("r_000" + std::to_string(k) + ".png")).string(), img);
  }
  const std::string rig_opt = " --rig '" + (dir / "rig.yaml").string() + "'";
  const std::string out = " -o '" + (dir / "t.csv").string() + "'";
  auto res = run_beatsim("track ssd --seed 320,240" + rig_opt + " --left '" + (dir / "l_%04d.png").string() +
                         "' --right '" + (dir / "r_%04d.png").string() + "'" + out);
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("frame 2"), std::string::npos) << res.err;
  EXPECT_NE(res.err.find("missing"), std::string::npos) << res.err;

  // Images whose size disagrees with the rig.
  cv::imwrite((dir / "s_0000.png").string(), cv::Mat(240, 320, CV_8U, cv::Scalar(0)));
  res = run_beatsim("track dots" + rig_opt + " --left '" + (dir / "s_%04d.png").string() + "' --right '" +
                    (dir / "s_%04d.png").string() + "'" + out);
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("320x240"), std::string::npos) << res.err;

  // A truncated PNG.
  {
    std::vector<uchar> bytes;
    cv::imencode(".png", img, bytes);
    std::ofstream((dir / "cut_0000.png").string(), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size() / 2));
  }
  res = run_beatsim("track ssd --seed 320,240" + rig_opt + " --left '" + (dir / "cut_%04d.png").string() +
                    "' --right '" + (dir / "cut_%04d.png").string() + "'" + out);
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("cut_0000.png"), std::string::npos) << res.err;

  // A rig file with a bad key.
  std::ofstream(dir / "bad_rig.yaml") << "%YAML:1.0\n---\nimage_width: 640\n";
  res = run_beatsim("rig show '" + (dir / "bad_rig.yaml").string() + "'");
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("is missing"), std::string::npos) << res.err;
  // A seed outside the image.
  res = run_beatsim("track ssd --seed 2,2" + rig_opt + " --left '" + (dir / "l_0000.png").string() +
                    "' --right '" + (dir / "r_0000.png").string() + "'" + out);
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("--seed"), std::string::npos) << res.err;
}

// Bad seed files: each a clear message naming the file (and line), exit 2.
TEST(Cli, TrackSsdBadSeedFileIsExitTwoWithAReason) {
  const auto dir = test::scratch_dir("cli_seeds");
  write_rig(test_render::membrane_rig(), dir / "rig.yaml");
  const cv::Mat img(480, 640, CV_8U, cv::Scalar(40));
  cv::imwrite((dir / "l_0000.png").string(), img);
  cv::imwrite((dir / "r_0000.png").string(), img);
  const std::string common = " --rig '" + (dir / "rig.yaml").string() + "' --left '" +
                             (dir / "l_%04d.png").string() + "' --right '" + (dir / "r_%04d.png").string() +
                             "' -o '" + (dir / "t.csv").string() + "'";
  const auto expect_error = [&](const std::string& args, const std::vector<std::string>& needles) {
    const auto res = run_beatsim("track ssd" + args + common);
    EXPECT_EQ(res.exit_code, 2) << args;
    for (const auto& n : needles) EXPECT_NE(res.err.find(n), std::string::npos) << args << ": " << res.err;
  };
  std::ofstream(dir / "garbled.txt") << "320,240\n12;40\n";
  std::ofstream(dir / "outside.txt") << "320,240\n\n5,5\n";
  std::ofstream(dir / "empty.txt") << "# nothing\n";
  expect_error(" --seed-file '" + (dir / "garbled.txt").string() + "'", {"garbled.txt line 2", "12;40"});
  expect_error(" --seed-file '" + (dir / "outside.txt").string() + "'", {"outside.txt line 3", "inside"});
  expect_error(" --seed-file '" + (dir / "empty.txt").string() + "'", {"empty.txt", "no U,V"});
  expect_error(" --seed-file '" + (dir / "missing.txt").string() + "'", {"missing.txt", "cannot read"});
  expect_error(" --seed 320,240 --seed-file '" + (dir / "empty.txt").string() + "'", {"exactly one"});
  expect_error("", {"exactly one"});
}

// rig import and show with the rational (8, Nx1) and tilted (14) models.
TEST(Cli, RigImportEightAndFourteenCoefficients) {
  const auto dir = test::scratch_dir("cli_models");
  const StereoRig rig = test_render::membrane_rig();
  for (int n : {8, 14}) {
    cv::Mat D = cv::Mat::zeros(n, 1, CV_64F);
    D.at<double>(0) = -0.1, D.at<double>(1) = 0.04, D.at<double>(5) = 0.01, D.at<double>(n - 1) = 0.002;
    const auto file = dir / ("m1_" + std::to_string(n) + ".yaml");
    {
      const auto mat = [](const Eigen::MatrixXd& e) {
        cv::Mat m(static_cast<int>(e.rows()), static_cast<int>(e.cols()), CV_64F);
        for (int i = 0; i < m.rows; ++i)
          for (int j = 0; j < m.cols; ++j) m.at<double>(i, j) = e(i, j);
        return m;
      };
      cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
      fs << "M1" << mat(rig.left.K) << "D1" << D << "M2" << mat(rig.right.K) << "D2" << cv::Mat(D.t()) << "R"
         << mat(rig.R) << "T" << mat(rig.T);
    }
    const auto out = dir / ("rig_" + std::to_string(n) + ".yaml");
    auto res = run_beatsim("rig import '" + file.string() + "' --size 640x480 -o '" + out.string() + "'");
    ASSERT_EQ(res.exit_code, 0) << res.err;
    const std::string count = std::to_string(n) + " / " + std::to_string(n) + " coefficients";
    EXPECT_NE(res.out.find(count), std::string::npos) << res.out;
    res = run_beatsim("rig show '" + out.string() + "'");
    ASSERT_EQ(res.exit_code, 0) << res.err;
    EXPECT_NE(res.out.find(count), std::string::npos) << res.out;
    EXPECT_EQ(read_rig(out).left.D.size(), n);
  }
}

TEST(Cli, CalibrateBouguetAndTooFewViews) {
  BEATSIM_REQUIRE_DATA("opencv_bouguet_stereo_chessboard");
  const auto data = test::data_dir() / "opencv_bouguet_stereo_chessboard";
  const auto dir = test::scratch_dir("cli_calib");
  auto res = run_beatsim("calibrate --left '" + (data / "left*.jpg").string() + "' --right '" +
                         (data / "right*.jpg").string() + "' --board 9x6 --square 30 -o '" +
                         (dir / "rig.yaml").string() + "' --world '" + (data / "left01.jpg").string() + "," +
                         (data / "right01.jpg").string() + "'");
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_NE(res.out.find("stereo RMS"), std::string::npos);
  EXPECT_NE(res.out.find("mean epipolar error"), std::string::npos);
  const StereoRig rig = read_rig(dir / "rig.yaml");
  EXPECT_NEAR(rig.baseline(), 99.8, 1.0);
  // The world frame: the board of left01 lies in z = 0, so its corners triangulate to z ~ 0.
  EXPECT_GT((rig.R_wl - Eigen::Matrix3d::Identity()).norm(), 0.1);
  res = run_beatsim("calibrate --left '" + (data / "left0[1-3].jpg").string() + "' --right '" +
                    (data / "right0[1-3].jpg").string() + "' --board 9x6 --square 30 -o '" +
                    (dir / "few.yaml").string() + "'");
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_NE(res.err.find("only 3 valid views"), std::string::npos) << res.err;
}

// SurgT: the side-by-side endoscope video with its calibration imported; the tracked point's
// disparity agrees with OpenCV's SGBM (an independent matcher) on the rectified first frame, and
// depth is steady over the 10 frames.
TEST(Cli, SurgTStereoVideoSsd) {
  BEATSIM_REQUIRE_DATA("surgt_endoscope_stereo_sample");
  const auto data = test::data_dir() / "surgt_endoscope_stereo_sample";
  const auto dir = test::scratch_dir("cli_surgt");
  auto res = run_beatsim("rig import '" + (data / "calibration.yaml").string() + "' --size 1280x1024 -o '" +
                         (dir / "rig.yaml").string() + "'");
  ASSERT_EQ(res.exit_code, 0) << res.err;
  // Two seeds from a file (the first is the one SGBM checks below), a comment and a blank line.
  std::ofstream(dir / "seeds.txt") << "# u,v\n640,512\n\n700.5, 480\n";
  res = run_beatsim("track ssd --rig '" + (dir / "rig.yaml").string() + "' --stereo-video '" +
                    (data / "video.mp4").string() + "' --seed-file '" + (dir / "seeds.txt").string() +
                    "' -o '" + (dir / "ssd.csv").string() + "'");
  ASSERT_EQ(res.exit_code, 0) << res.err;
  std::string header;
  const auto all = read_csv(dir / "ssd.csv", header);
  EXPECT_EQ(header, "frame,point,x,y,z,valid");
  ASSERT_EQ(all.size(), 20u);
  std::vector<std::vector<double>> rows;  // point 0, with the point column removed
  for (size_t k = 0; k < all.size(); ++k) {
    EXPECT_EQ(all[k][0], static_cast<double>(k / 2));
    EXPECT_EQ(all[k][1], static_cast<double>(k % 2));
    EXPECT_EQ(all[k][5], 1.0) << "row " << k;
    if (k % 2 == 0) rows.push_back({all[k][0], all[k][2], all[k][3], all[k][4], all[k][5]});
  }
  ASSERT_EQ(rows.size(), 10u);
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k][4], 1.0);
    EXPECT_GT(rows[k][3], 30.0);
    EXPECT_LT(rows[k][3], 150.0);
    if (k > 0) {
      EXPECT_LT(std::abs(rows[k][3] - rows[k - 1][3]), 1.0) << "frame " << k;
    }
  }
  // Independent check of frame 0's depth with SGBM on our rectified pair.
  const StereoRig rig = read_rig(dir / "rig.yaml");
  RectifyOptions zero;  // SurgT's own convention, so SGBM's disparity range starts at 0
  zero.zero_disparity = true;
  const Rectifier rect(rig, zero);
  cv::VideoCapture cap((data / "video.mp4").string());
  cv::Mat frame, gray, l, r;
  ASSERT_TRUE(cap.read(frame));
  cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  rect.rectify(Side::left, gray(cv::Rect(0, 0, 1280, 1024)), l);
  rect.rectify(Side::right, gray(cv::Rect(1280, 0, 1280, 1024)), r);
  auto sgbm = cv::StereoSGBM::create(0, 160, 9, 8 * 81, 32 * 81, 1, 0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp;
  sgbm->compute(l, r, disp);
  const Eigen::Vector2d pl = rect.to_rectified(Side::left, {640, 512});
  std::vector<double> d;
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -3; dx <= 3; ++dx) {
      const short v = disp.at<short>(static_cast<int>(pl.y()) + dy, static_cast<int>(pl.x()) + dx);
      if (v > 0) d.push_back(v / 16.0);
    }
  ASSERT_GT(d.size(), 10u);
  std::sort(d.begin(), d.end());
  const double z_sgbm = -rect.f_tx() / d[d.size() / 2];
  // Our z is in the world (= left camera) frame; the rectified frame differs by R1, a tiny rotation.
  std::printf("SurgT frame 0: SSD depth %.2f mm, SGBM depth %.2f mm (disparity %.2f px)\n", rows[0][3],
              z_sgbm, d[d.size() / 2]);
  EXPECT_NEAR(rows[0][3], z_sgbm, 0.02 * z_sgbm);
}

// Hamlyn phantom: one de-interlaced stereo frame, zero distortion, 5.5 mm baseline. Scanline SSD on
// the rectified pair inside the mask gives depths in the phantom's range and steady neighbours.
TEST(Cli, HamlynPhantomDepthSanity) {
  BEATSIM_REQUIRE_DATA("hamlyn_heart_phantom_f7_frame100");
  const auto data = test::data_dir() / "hamlyn_heart_phantom_f7_frame100";
  const auto read_numbers = [](const std::filesystem::path& f) {
    std::ifstream in(f);
    std::vector<double> v;
    double x;
    while (in >> x) v.push_back(x);
    return v;
  };
  StereoRig rig;
  rig.image_width = 360;
  rig.image_height = 288;
  const auto kl = read_numbers(data / "calib.left.intrinsic.txt"),
             kr = read_numbers(data / "calib.right.intrinsic.txt");
  const auto l2r = read_numbers(data / "calib.l2r.4x4");
  ASSERT_EQ(kl.size(), 9u);
  ASSERT_EQ(l2r.size(), 16u);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      rig.left.K(i, j) = kl[static_cast<size_t>(3 * i + j)];
      rig.right.K(i, j) = kr[static_cast<size_t>(3 * i + j)];
      rig.R(i, j) = l2r[static_cast<size_t>(4 * i + j)];
    }
  for (int i = 0; i < 3; ++i) rig.T(i) = l2r[static_cast<size_t>(4 * i + 3)];
  // The file's rotation is printed to 6 digits: re-orthonormalise it (SVD) before the rig check.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(rig.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  rig.R = svd.matrixU() * svd.matrixV().transpose();
  validate_rig(rig, "hamlyn");
  const Rectifier rect(rig);
  cv::Mat l, r;
  rect.rectify(Side::left, cv::imread((data / "f7_dynamic_deint_L_0100.png").string(), cv::IMREAD_GRAYSCALE),
               l);
  rect.rectify(Side::right, cv::imread((data / "f7_dynamic_deint_R_0100.png").string(), cv::IMREAD_GRAYSCALE),
               r);
  // Depths 20-300 mm.
  const int d_min = static_cast<int>(std::floor(rect.disparity_at_depth(300)));
  const int d_max = static_cast<int>(std::ceil(rect.disparity_at_depth(20)));
  std::vector<double> z;
  for (int y = 60; y < 230; y += 10)
    for (int x = 100; x < 300; x += 10) {
      const ScanlineMatch m = match_along_scanline(l, r, {x, y}, d_min, d_max);
      if (!m.valid || m.sharpness < 0.02) continue;
      z.push_back(-rect.f_tx() / (x - m.x_right - (rect.cx(Side::left) - rect.cx(Side::right))));
    }
  ASSERT_GT(z.size(), 50u);
  std::sort(z.begin(), z.end());
  const double median = z[z.size() / 2], q1 = z[z.size() / 4], q3 = z[3 * z.size() / 4];
  std::printf("Hamlyn phantom: %zu matches, depth median %.1f mm, IQR %.1f-%.1f mm (baseline %.2f mm)\n",
              z.size(), median, q1, q3, rig.baseline());
  EXPECT_GT(median, 30);  // an endoscope-to-phantom distance of a few centimetres
  EXPECT_LT(median, 150);
  EXPECT_LT(q3 - q1, 0.5 * median);  // a smooth surface, not scattered mismatches
}

}  // namespace
}  // namespace beatsim::vision
