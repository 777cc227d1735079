// `beatsim session` as a user meets it: a short headless run writes the per-tick CSV and the
// summary JSON with the agreed keys; bad input exits 2 naming the option.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/run_command.hpp"

namespace beatsim::test {
namespace {

using ::testing::HasSubstr;

TEST(SessionCli, ShortRunWritesLogAndSummary) {
  const auto dir = scratch_dir("session_cli");
  const auto r =
      run_beatsim("session --vision scripted --model synthetic --device phantom-sim --duration 1.5 --log '" +
                  (dir / "ticks.csv").string() + "' --summary '" + (dir / "summary.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("session: "));
  const std::string json = slurp(dir / "summary.json");
  for (const char* key : {"\"ticks_total\"", "\"ticks_late\"", "\"ticks_missed\"", "\"compute_us_p50\"",
                          "\"compute_us_p999\"", "\"force_max_N\"", "\"scheduling\""})
    EXPECT_THAT(json, HasSubstr(key));
  std::ifstream csv(dir / "ticks.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_THAT(header, HasSubstr("time_s,stylus_x_mm"));
  EXPECT_THAT(header, HasSubstr("model_age_s"));
  int rows = 0, contact = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::stringstream s(line);
    std::string cell;
    for (int i = 0; i < 8; ++i) std::getline(s, cell, ',');
    contact += cell == "1";
  }
  // Rows = executed ticks (deadlines passed while descheduled are skipped and counted).
  const auto pos = json.find("\"ticks_total\": ");
  ASSERT_NE(pos, std::string::npos);
  EXPECT_EQ(rows, std::stoi(json.substr(pos + 15)));
  EXPECT_GT(rows, 1000);
  EXPECT_GT(contact, 100);  // the simulated hand presses the membrane within the first second
}

// The run-time switches from the command line: the summary and every logged tick name the modes.
TEST(SessionCli, CollisionAndForceOptions) {
  const auto dir = scratch_dir("session_cli_modes");
  const auto r = run_beatsim(
      "session --vision scripted --model fem --set mesh.edge_length=8 --device phantom-sim --duration 1.2 "
      "--collision paper --force roark --log '" +
      (dir / "ticks.csv").string() + "' --summary '" + (dir / "summary.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("Roark eq. 4.1, membrane plate"));
  const std::string json = slurp(dir / "summary.json");
  EXPECT_THAT(json, HasSubstr("\"collision\": \"paper\""));
  EXPECT_THAT(json, HasSubstr("\"force_source\": \"roark\""));
  EXPECT_THAT(json, HasSubstr("\"mode_switches\": 0"));
  std::ifstream csv(dir / "ticks.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_THAT(header, HasSubstr(",paper_collision,roark_force"));
  int rows = 0, tagged = 0;
  while (std::getline(csv, line)) {
    ++rows;
    tagged += line.size() > 4 && line.compare(line.size() - 4, 4, ",1,1") == 0;
  }
  EXPECT_GT(rows, 500);
  EXPECT_EQ(tagged, rows);

  const auto bad = run_beatsim("session --vision scripted --model synthetic --duration 1 --collision gjk");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--collision 'gjk'"));
  const auto none = run_beatsim("session --vision scripted --model synthetic --duration 1 --force roark");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("--force roark"));
}

TEST(SessionCli, ScriptedDeviceFromCsv) {
  const auto dir = scratch_dir("session_cli_scripted");
  std::ofstream(dir / "path.csv") << "t_s,x_mm,y_mm,z_mm\n0,0,0,5\n0.5,0,0,-2\n1,0,0,5\n";
  const auto r = run_beatsim("session --vision scripted --model synthetic --duration 1 --device 'scripted:" +
                             (dir / "path.csv").string() + "' --summary '" + (dir / "s.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(slurp(dir / "s.json"), HasSubstr("\"device\": \"scripted\""));
}

TEST(SessionCli, VisionDropOutTripsTheWatchdogAndKeepsTheLastGoodModel) {
  const auto dir = scratch_dir("session_cli_dropout");
  const auto r = run_beatsim(
      "session --vision scripted --model synthetic --duration 1.5 --vision-dropout 0.5:0.4 --summary '" +
      (dir / "s.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = slurp(dir / "s.json");
  SCOPED_TRACE(json);
  auto number = [&](const std::string& key) {
    const auto pos = json.find("\"" + key + "\": ");
    return pos == std::string::npos ? -1.0 : std::stod(json.substr(pos + key.size() + 4));
  };
  EXPECT_GE(number("frames_invalid"), 8);
  // The model thread takes only the newest frame, so it may never see some invalid ones.
  EXPECT_GE(number("models_rejected"), 1);
  EXPECT_LE(number("models_rejected"), number("frames_invalid"));
  EXPECT_GE(number("watchdog_trips"), 1);
  EXPECT_EQ(number("nonfinite_forces"), 0);
}

TEST(SessionCli, RealVisionOnTheTwinDrivesTheFemAndADropOutKeepsTheLastGoodModel) {
  const auto dir = scratch_dir("session_cli_twin");
  const auto r = run_beatsim(
      "session --vision twin --set mesh.edge_length=8 --twin-frames 10 --supersample 1 --duration 2.5 "
      "--vision-dropout 1.2:0.4 --summary '" +
      (dir / "s.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("rendering the twin"));  // progress of the pre-rendering
  const std::string json = slurp(dir / "s.json");
  SCOPED_TRACE(json);
  auto number = [&](const std::string& key) {
    const auto pos = json.find("\"" + key + "\": ");
    return pos == std::string::npos ? -1.0 : std::stod(json.substr(pos + key.size() + 4));
  };
  EXPECT_THAT(json, HasSubstr("dot tracker + triangulation on twin"));
  EXPECT_THAT(json, HasSubstr("fem driven by vision"));
  EXPECT_GE(number("frames"), 50);
  EXPECT_GE(number("frames_invalid"), 8);
  EXPECT_GE(number("models_rejected"), 1);
  EXPECT_GE(number("watchdog_trips"), 1);
  EXPECT_EQ(number("nonfinite_forces"), 0);
  EXPECT_GT(number("contact_ticks"), 100);  // the simulated hand pressed the tracked membrane
  EXPECT_GT(number("force_max_N"), 0.1);
}

TEST(SessionCli, HeartPatchRunsOnTheTwinsBeatingHeartWithTheSsdTracker) {
  const auto dir = scratch_dir("session_cli_heart");
  const auto r =
      run_beatsim("session --scene heart_patch --twin-frames 8 --supersample 1 --duration 2 --summary '" +
                  (dir / "s.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = slurp(dir / "s.json");
  SCOPED_TRACE(json);
  auto number = [&](const std::string& key) {
    const auto pos = json.find("\"" + key + "\": ");
    return pos == std::string::npos ? -1.0 : std::stod(json.substr(pos + key.size() + 4));
  };
  EXPECT_THAT(json, HasSubstr("SSD tracker"));
  EXPECT_THAT(json, HasSubstr("heart patch, base held"));
  EXPECT_GE(number("frames"), 40);
  EXPECT_LE(number("frames_invalid"), 2);
  EXPECT_GT(number("contact_ticks"), 100);  // the hand pressed the dome
  EXPECT_EQ(number("nonfinite_forces"), 0);
  // Only the twin drives the heart: scripted motion is refused, naming the option.
  const auto bad = run_beatsim("session --scene heart_patch --vision scripted --duration 1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--vision"));
}

TEST(SessionCli, RecordedFramesAreTrackedAndDriveTheFem) {
  // A recorded sequence as `beatsim track` takes it: the twin's indentation frames written to PNG.
  const auto dir = scratch_dir("session_cli_recorded");
  const auto frames = dir / "frames";
  auto r = run_beatsim("twin membrane -o '" + frames.string() + "' --deflection 0:0.5:2 --supersample 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_beatsim("session --vision recorded --left '" + (frames / "left_%04d.png").string() + "' --right '" +
                  (frames / "right_%04d.png").string() + "' --rig '" + (frames / "rig.yaml").string() +
                  "' --set mesh.edge_length=8 --duration 1.5 --summary '" + (dir / "s.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = slurp(dir / "s.json");
  SCOPED_TRACE(json);
  auto number = [&](const std::string& key) {
    const auto pos = json.find("\"" + key + "\": ");
    return pos == std::string::npos ? -1.0 : std::stod(json.substr(pos + key.size() + 4));
  };
  EXPECT_THAT(json, HasSubstr("dot tracker + triangulation on recorded frames"));
  EXPECT_THAT(json, HasSubstr("5 frames looped"));
  EXPECT_GE(number("frames"), 30);
  EXPECT_LE(number("frames_invalid"), number("frames") / 4);
  EXPECT_GE(number("solves"), 20);
  EXPECT_EQ(number("nonfinite_forces"), 0);
}

TEST(SessionCli, BadInputExitsTwoNamingTheOption) {
  auto r = run_beatsim("session --device wand --duration 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--device"));
  r = run_beatsim("session --vision scripted --model synthetic --duration -3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--duration"));
  r = run_beatsim(
      "session --vision scripted --model synthetic --device scripted:/nonexistent.csv --duration 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("nonexistent.csv"));
  r = run_beatsim("session --vision webcam --duration 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--vision"));
  r = run_beatsim("session --vision recorded --left 'l_%04d.png' --duration 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--right"));
}

TEST(SessionCli, HelpTeaches) {
  const auto r = run_beatsim("session --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("Example: beatsim session"));
  EXPECT_THAT(r.out, HasSubstr("ticks_missed"));
}

}  // namespace
}  // namespace beatsim::test
