// The view, replay and report commands end to end (off screen, under xvfb-run).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "render/session.hpp"
#include "render/vtk_io.hpp"
#include "tests/render/png_checks.hpp"
#include "tests/support/run_command.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;
using test::run_beatsim;

const std::array<int, 3> kBackground{31, 33, 41};

// A scripted hand for `view --device scripted:FILE`: from 6 mm above the membrane's centre down to
// depth_mm below its rest top (z = 0) by t = 0.4 s, held to the end.
fs::path press_file(const fs::path& dir, const std::string& name, double depth_mm) {
  const fs::path f = dir / (name + ".csv");
  std::ofstream out(f);
  out << "t_s,x_mm,y_mm,z_mm\n0,0,0,6\n0.4,0,0," << -depth_mm << "\n100,0,0," << -depth_mm << "\n";
  return f;
}

// Column c of a CSV with a header, by name.
std::vector<double> csv_column(const fs::path& file, const std::string& name) {
  std::ifstream in(file);
  std::string line, cell;
  std::getline(in, line);
  std::stringstream hs(line);
  int col = -1;
  for (int k = 0; std::getline(hs, cell, ','); ++k)
    if (cell == name) col = k;
  std::vector<double> v;
  while (col >= 0 && std::getline(in, line)) {
    std::stringstream ss(line);
    for (int k = 0; std::getline(ss, cell, ','); ++k)
      if (k == col) v.push_back(std::stod(cell));
  }
  return v;
}

// The scripted beat (no twin to render first) on a coarse membrane: a quick session.
const std::string kCoarse = " --scene membrane --set mesh.edge_length=8 --vision scripted --no-realtime ";

TEST(RenderCli, ViewRunsTheFemSessionAndShowsTheSurface) {
  const fs::path dir = test::scratch_dir("cli_view_shot");
  // The whole pipeline: the twin's membrane, tracked dots driving the FEM, the haptic loop.
  const auto r = run_beatsim(std::string("view --scene membrane --set mesh.edge_length=8 --no-realtime ") +
                             "--offscreen --width 400 --height 300 --duration 1.2 --device scripted:'" +
                             press_file(dir, "press", 3).string() + "' --time 0.9 --screenshot '" +
                             (dir / "v.png").string() + "' --summary '" + (dir / "s.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto img = test::read_png(dir / "v.png");
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 300);
  EXPECT_GT(test::distance(img.at(200, 150), kBackground), 60);  // the membrane in the middle
  EXPECT_LE(test::distance(img.at(3, 150), kBackground), 6);     // background at the edge
  // The session really ran: FEM solves at the FEM rate, the servo loop at 1 kHz, frames timed.
  const std::string js = test::slurp(dir / "s.json");
  for (const char* key : {"\"frame_ms_p50\"", "\"frame_ms_p99\"", "\"fem_solves\"", "\"haptic_ticks\""})
    EXPECT_NE(js.find(key), std::string::npos) << key;
  EXPECT_NE(r.out.find("frame ms p50"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("driven by vision"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dot tracker"), std::string::npos) << r.err;
}

TEST(RenderCli, ViewRunsTheHeartPatchHeldAtItsBase) {
  const fs::path dir = test::scratch_dir("cli_view_heart");
  const auto r = run_beatsim(
      "view --scene heart_patch --no-realtime --offscreen --width 400 --height 300 "
      "--duration 1 --screenshot '" +
      (dir / "h.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto img = test::read_png(dir / "h.png");
  EXPECT_GT(test::distance(img.at(200, 150), kBackground), 60);
  EXPECT_LE(test::distance(img.at(3, 150), kBackground), 6);
  EXPECT_NE(r.err.find("base held"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("SSD tracker"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("FEM solves"), std::string::npos) << r.out;
}

TEST(RenderCli, RecordReplayReportRoundTrip) {
  const fs::path dir = test::scratch_dir("cli_session");
  const fs::path s1 = dir / "deep", s2 = dir / "gentle";
  auto r = run_beatsim("view" + kCoarse +
                       "--offscreen --width 320 --height 240 --duration 1.5 --fps 10 --device scripted:'" +
                       press_file(dir, "deep", 6).string() + "' --record '" + s1.string() + "' --summary '" +
                       s1.string() + ".json'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_beatsim("view" + kCoarse +
                  "--offscreen --width 320 --height 240 --duration 1.5 --fps 10 --device scripted:'" +
                  press_file(dir, "gentle", 0.5).string() + "' --record '" + s2.string() + "' --frames '" +
                  (dir / "movie").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // A PNG per frame at the session's times: as many as the surface series has steps.
  EXPECT_TRUE(fs::exists(dir / "movie" / "frame_000009.png"));
  const auto movie = static_cast<std::size_t>(std::distance(fs::directory_iterator(dir / "movie"), {}));
  EXPECT_EQ(movie, read_pvd(s2 / "surface.pvd").size());

  // The servo loop's own log: one sample per servo tick (the count the session summary reports),
  // 1 ms apart.
  const SessionLog log = read_session_log(s1);
  const std::string js = test::slurp(s1.string() + ".json");
  const auto at = js.find("\"haptic_ticks\": ");
  ASSERT_NE(at, std::string::npos) << js;
  EXPECT_EQ(log.samples.size(), std::stoul(js.substr(at + 16)));
  EXPECT_GT(log.samples.size(), 500u);
  std::vector<double> dt;
  for (size_t i = 1; i < log.samples.size(); ++i) dt.push_back(log.samples[i].t - log.samples[i - 1].t);
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  EXPECT_NEAR(dt[dt.size() / 2], 1e-3, 1e-5);
  // The surface series: ~10 fps with increasing true times; the FEM surface pressed down further
  // by the deep press than by the gentle one (lowest point over the session: both see the beat's
  // trough, the deep one adds the dent of a force > 1 N).
  auto lowest = [](const fs::path& s) {
    const auto steps = read_pvd(s / "surface.pvd");
    EXPECT_GE(steps.size(), 10u);
    EXPECT_LE(steps.size(), 16u);
    double z = 1e9;
    for (size_t i = 0; i < steps.size(); ++i) {
      if (i > 0) {
        EXPECT_GT(steps[i].first, steps[i - 1].first);
      }
      const PolyFrame f = read_vtp(steps[i].second, "displacement");
      EXPECT_EQ(f.values.cols(), 3);
      z = std::min(z, f.points.col(2).minCoeff());
    }
    return z;
  };
  EXPECT_LT(lowest(s1), lowest(s2) - 0.2);
  // The membrane's 31 dots with their validity; those under the stylus are lost.
  const auto dot_steps = read_pvd(s1 / "dots.pvd");
  ASSERT_GE(dot_steps.size(), 10u);
  const PolyFrame d = read_vtp(dot_steps.back().second, "valid");
  ASSERT_EQ(d.points.rows(), 31);
  EXPECT_GT((d.values.array() == 0).count(), 0);

  r = run_beatsim("replay '" + s1.string() + "' --offscreen --width 320 --height 240 --fps 5 --frames '" +
                  (dir / "frames").string() + "' --time 0.5 --screenshot '" + (dir / "r.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000005.png"));
  EXPECT_GT(test::distance(test::read_png(dir / "r.png").at(160, 120), kBackground), 60);

  r = run_beatsim("report '" + s1.string() + "' '" + s2.string() + "' -o '" + (dir / "report").string() +
                  "' --safe-limit 1.0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = test::slurp(dir / "report" / "report.md");
  for (const char* key : {"peak force (N)", "time above safe limit (s)", "contact time (s)",
                          "stylus path length (mm)", "force.png", "| deep | gentle |"})
    EXPECT_NE(md.find(key), std::string::npos) << key;
  EXPECT_TRUE(fs::exists(dir / "report" / "force.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "path.png"));
  // The printed peak force equals the largest |F| of the log's rows, computed here independently.
  const auto fx = csv_column(s1 / "session.csv", "force_x_N"),
             fy = csv_column(s1 / "session.csv", "force_y_N"),
             fz = csv_column(s1 / "session.csv", "force_z_N");
  ASSERT_EQ(fx.size(), log.samples.size());
  double peak = 0;
  for (size_t i = 0; i < fx.size(); ++i)
    peak = std::max(peak, std::sqrt(fx[i] * fx[i] + fy[i] * fy[i] + fz[i] * fz[i]));
  std::stringstream out(r.out);
  std::string line;
  std::getline(out, line);  // header
  std::getline(out, line);  // deep
  const auto first = line.find(','), second = line.find(',', first + 1);
  EXPECT_NEAR(std::stod(line.substr(first + 1, second - first - 1)), peak, 1e-3 * peak + 1e-5);
  EXPECT_GT(peak, 1.0);  // 6 mm into the membrane through the 3 N/mm coupling
}

TEST(RenderCli, CompareWritesItsCharts) {
  const fs::path dir = test::scratch_dir("cli_compare_charts");
  const auto r = run_beatsim(
      "compare --scene membrane --quick --load-radii 0:10:10 --deflection 0:1:4 "
      "--set mesh.edge_length=6 -o '" +
      dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"force_deflection_p0_t1.6_r1.5.png", "force_deflection_p10_t1.6_r1.5.png"}) {
    ASSERT_TRUE(fs::exists(dir / name)) << name;
    const auto img = test::read_png(dir / name);
    // FEM pressure, FEM rigid tip and Roark each draw a line (Tableau blue, red, green).
    EXPECT_GT(test::count_near(img, {31, 119, 180}, 60), 200) << name;
    EXPECT_GT(test::count_near(img, {214, 39, 40}, 60), 200) << name;
    EXPECT_GT(test::count_near(img, {44, 160, 44}, 60), 200) << name;
  }
  ASSERT_TRUE(fs::exists(dir / "convergence.png"));
  EXPECT_GT(test::count_near(test::read_png(dir / "convergence.png"), {31, 119, 180}, 60), 30);
}

TEST(RenderCli, BadInputExitsTwoWithAMessage) {
  auto r = run_beatsim("view --offscreen --device nonsense --screenshot /tmp/x.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--device"), std::string::npos) << r.err;
  r = run_beatsim("view --screenshot /tmp/x.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--offscreen"), std::string::npos) << r.err;
  r = run_beatsim("replay /nonexistent/session --offscreen");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/session"), std::string::npos) << r.err;
  r = run_beatsim("report /nonexistent/session -o /tmp/r");
  EXPECT_EQ(r.exit_code, 2);
  r = run_beatsim("view --offscreen --fps 0");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace beatsim::render
