// The main job, shortened (--quick): every experiment runs end to end on the twin and the floors
// of the main job hold. The twin's truth comes from a finer reference mesh and its own camera model,
// not from the estimators (DESIGN.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "tests/support/run_command.hpp"

namespace beatsim::test {
namespace {

double metric(const std::string& json, const std::string& group, const std::string& key) {
  const auto g = json.find("\"" + group + "\"");
  if (g == std::string::npos) return NAN;
  const auto k = json.find("\"" + key + "\": ", g);
  if (k == std::string::npos) return NAN;
  return std::stod(json.substr(k + key.size() + 4));
}

TEST(MainJob, QuickRunMeetsTheFloorsAndWritesTheReport) {
  const auto dir = scratch_dir("main_job");
  const auto r = run_beatsim("run --quick -o '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("[3/3]"));  // progress
  const std::string json = slurp(dir / "metrics.json");
  EXPECT_LE(metric(json, "indentation", "center_disp_rms_mm"), 0.05);
  EXPECT_LE(metric(json, "indentation", "force_fem_rms_rel"), 0.05);
  EXPECT_LE(metric(json, "trajectory", "rms_mm"), 0.3);
  EXPECT_LE(metric(json, "beating", "rms_mm"), 0.5);
  EXPECT_GE(metric(json, "beating", "residual_ratio"), 5.0);
  const std::string report = slurp(dir / "report.md");
  EXPECT_THAT(report, ::testing::HasSubstr("| floor | measured | met |"));
  EXPECT_THAT(report, ::testing::Not(::testing::HasSubstr("**no**")));
  for (const char* f :
       {"indentation/indentation.csv", "indentation/indentation_centre.pvd", "indentation/figure7_centre.png",
        "trajectory/trajectory.pvd", "beating/beating.pvd", "beating/stabilised_residual.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
}

TEST(MainJob, BadSceneIsRejected) {
  const auto r = run_beatsim("experiment indentation --scene heart_patch --no-charts -o /tmp/beatsim-bad");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("membrane"));
}

// Recorded frames in place of the twin: the SurgT endoscope's side-by-side video (SOURCES.md 3).
TEST(MainJob, TrajectoryRunsOnRecordedStereoVideo) {
  BEATSIM_REQUIRE_DATA("surgt_endoscope_stereo_sample");
  const auto data = data_dir() / "surgt_endoscope_stereo_sample";
  const auto dir = scratch_dir("recorded_trajectory");
  ASSERT_EQ(run_beatsim("rig import '" + (data / "calibration.yaml").string() + "' --size 1280x1024 -o '" +
                        (dir / "rig.yaml").string() + "'")
                .exit_code,
            0);
  const std::string common = " --stereo-video '" + (data / "video.mp4").string() + "' --rig '" +
                             (dir / "rig.yaml").string() + "' --fps 25 --no-charts -o '" + dir.string() + "'";
  const auto r = run_beatsim("experiment trajectory --seed-px 640,512" + common);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("trajectory.valid_fraction = 1"));
  std::istringstream csv(slurp(dir / "trajectory" / "trajectory.csv"));
  int rows = -1;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 10);  // the sample holds 10 frames
  const auto bad = run_beatsim("experiment trajectory --seed-px 640" + common);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, ::testing::HasSubstr("--seed-px"));
}

}  // namespace
}  // namespace beatsim::test
