// The view, replay and report commands end to end (off screen, under xvfb-run).
#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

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

TEST(RenderCli, ViewScreenshotShowsTheSurface) {
  const fs::path dir = test::scratch_dir("cli_view_shot");
  const auto r = run_beatsim("view --scene membrane --offscreen --width 400 --height 300 --screenshot '" +
                             (dir / "v.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto img = test::read_png(dir / "v.png");
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 300);
  EXPECT_GT(test::distance(img.at(200, 150), kBackground), 60);
  EXPECT_LE(test::distance(img.at(3, 150), kBackground), 6);
  // Mid press at 4.5 mm: the dent is red somewhere near the centre of the image.
  int red = 0;
  for (int y = 75; y < 225; ++y)
    for (int x = 100; x < 300; ++x)
      red += img.at(x, y)[0] > 180 && img.at(x, y)[1] < 80 && img.at(x, y)[2] < 80;
  EXPECT_GT(red, 30);
}

TEST(RenderCli, RecordReplayReportRoundTrip) {
  const fs::path dir = test::scratch_dir("cli_session");
  const fs::path s1 = dir / "deep", s2 = dir / "gentle";
  auto r =
      run_beatsim("view --offscreen --width 320 --height 240 --duration 1 --fps 10 --depth 4.5 --record '" +
                  s1.string() + "' --vtk '" + (dir / "vtk").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_beatsim("view --offscreen --width 320 --height 240 --duration 1 --fps 10 --depth 1 --record '" +
                  s2.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // The .vtu series: 11 steps at i / 10 s, each with a displacement array, read by VTK.
  const auto steps = read_pvd(dir / "vtk" / "volume.pvd");
  ASSERT_EQ(steps.size(), 11u);
  double max_u = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_NEAR(steps[i].first, i / 10.0, 1e-12);
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName(steps[i].second.c_str());
    reader->Update();
    vtkDataArray* u = reader->GetOutput()->GetPointData()->GetArray("displacement");
    ASSERT_NE(u, nullptr) << steps[i].second;
    for (vtkIdType p = 0; p < u->GetNumberOfTuples(); ++p)
      max_u = std::max(max_u, std::abs(u->GetComponent(p, 2)));
  }
  EXPECT_NEAR(max_u, 4.5, 0.5);  // the scripted press reaches its depth at mid time

  // 1 kHz samples over 1 s; the surface series at 10 fps.
  const SessionLog log = read_session_log(s1);
  EXPECT_EQ(log.samples.size(), 1001u);
  EXPECT_EQ(read_pvd(s1 / "surface.pvd").size(), 11u);
  // The membrane's 31 dots (paper 5.1) with their validity; some are lost under the stylus.
  const auto dot_steps = read_pvd(s1 / "dots.pvd");
  ASSERT_EQ(dot_steps.size(), 11u);
  int lost = 0;
  for (const auto& [t, file] : dot_steps) {
    const PolyFrame d = read_vtp(file, "valid");
    ASSERT_EQ(d.points.rows(), 31);
    lost += static_cast<int>((d.values.array() == 0).count());
  }
  EXPECT_GT(lost, 0);

  r = run_beatsim("replay '" + s1.string() + "' --offscreen --width 320 --height 240 --fps 5 --frames '" +
                  (dir / "frames").string() + "' --time 0.5 --screenshot '" + (dir / "r.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000005.png"));
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_000006.png"));
  EXPECT_GT(test::distance(test::read_png(dir / "r.png").at(160, 120), kBackground), 60);
  EXPECT_NE(r.err.find("WARNING"), std::string::npos) << "4.5 mm exceeds the 1.5 N default: " << r.err;

  r = run_beatsim("report '" + s1.string() + "' '" + s2.string() + "' -o '" + (dir / "report").string() +
                  "' --safe-limit 1.0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = test::slurp(dir / "report" / "report.md");
  for (const char* key : {"peak force (N)", "time above safe limit (s)", "contact time (s)",
                          "stylus path length (mm)", "force.png", "| deep | gentle |"})
    EXPECT_NE(md.find(key), std::string::npos) << key;
  EXPECT_TRUE(fs::exists(dir / "report" / "force.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "path.png"));
  // The printed peak force equals the largest |F| of the CSV rows, computed here independently.
  double peak = 0;
  std::ifstream csv(s1 / "session.csv");
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string c;
    std::vector<double> v;
    while (std::getline(ss, c, ',')) v.push_back(std::stod(c));
    peak = std::max(peak, std::sqrt(v[7] * v[7] + v[8] * v[8] + v[9] * v[9]));
  }
  std::stringstream out(r.out);
  std::getline(out, line);  // header
  std::getline(out, line);  // deep
  const auto first = line.find(','), second = line.find(',', first + 1);
  EXPECT_NEAR(std::stod(line.substr(first + 1, second - first - 1)), peak, 1e-4 * peak);
  EXPECT_GT(peak, 1.0);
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
  auto r = run_beatsim("view --offscreen --colour-by von-mises --screenshot /tmp/x.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--colour-by"), std::string::npos) << r.err;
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
