// `beatsim twin` as a user meets it: files, CSV contracts, exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "tests/support/run_command.hpp"
#include "vision/rig.hpp"

namespace beatsim::test {
namespace {

using ::testing::HasSubstr;

int lines(const std::string& text) {
  std::istringstream in(text);
  std::string l;
  int n = 0;
  while (std::getline(in, l)) ++n;
  return n;
}

TEST(TwinCli, MembraneWritesPairsRigAndTruth) {
  const auto dir = scratch_dir("twin_cli_membrane");
  const auto r = run_beatsim("twin membrane -o '" + dir.string() + "' --deflection 0:2.5:5 --supersample 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"left_0000.png", "right_0000.png", "left_0002.png", "right_0002.png", "rig.yaml"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  const cv::Mat img = cv::imread((dir / "left_0002.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_NO_THROW(vision::read_rig(dir / "rig.yaml"));
  const std::string truth = slurp(dir / "truth.csv");
  EXPECT_THAT(
      truth, ::testing::StartsWith("frame,deflection_mm,node,x,y,z,left_u,left_v,right_u,right_v,visible\n"));
  EXPECT_EQ(lines(truth), 1 + 3 * 31);
  // The centre dot (node 15) of the last frame sits 5 mm below the rest plane.
  std::istringstream in(truth);
  std::string line;
  bool found = false;
  while (std::getline(in, line))
    if (line.rfind("2,5,15,", 0) == 0) {
      std::vector<double> v;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
      EXPECT_NEAR(v[5], -5.0, 1e-6);
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(TwinCli, ChessboardAndHeartSequences) {
  const auto dir = scratch_dir("twin_cli_seq");
  auto r = run_beatsim("twin chessboard -o '" + (dir / "c").string() + "' --frames 2 --supersample 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "c" / "left_0002.png"));  // the world pair after 2 poses
  EXPECT_EQ(lines(slurp(dir / "c" / "poses.csv")), 1 + 3);
  EXPECT_EQ(lines(slurp(dir / "c" / "corners.csv")), 1 + 3 * 54);
  r = run_beatsim("twin heart -o '" + (dir / "h").string() + "' --frames 2 --supersample 1 --motion beating");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "h" / "right_0001.png"));
  EXPECT_THAT(slurp(dir / "h" / "truth.csv"), HasSubstr("frame,time_s,point,u,v,x,y,z,"));
}

TEST(TwinCli, BadInputExitsWithTwoAndSaysWhy) {
  const auto dir = scratch_dir("twin_cli_bad");
  auto r = run_beatsim("twin membrane -o '" + dir.string() + "' --noise -3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("noise_sigma"));
  r = run_beatsim("twin heart -o '" + dir.string() + "' --motion wobble");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--motion"));
  r = run_beatsim("twin membrane -o '" + dir.string() + "' --rig /nonexistent/rig.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/rig.yaml"));
  r = run_beatsim("twin membrane -o '" + dir.string() + "' --load 50,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--load"));
  r = run_beatsim("twin heart -o '" + dir.string() + "' --scene membrane");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("heart_patch"));
}

}  // namespace
}  // namespace beatsim::test
