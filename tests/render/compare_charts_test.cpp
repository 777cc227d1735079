// The plots of `beatsim compare`: tables in the study's CSV format (written here from simple
// linear stiffnesses, not by the study) are read back into curves and drawn; pixel checks that
// each chart shows its three lines rising left to right, and that the convergence chart shows
// both element orders. Bad tables name the file, the line and the column.
#include <gtest/gtest.h>

#include <fstream>

#include "render/charts.hpp"
#include "render/compare_charts.hpp"
#include "tests/render/png_checks.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;
using test::count_near;
using test::read_png;

std::array<int, 3> rgb(std::array<unsigned char, 3> c) { return {c[0], c[1], c[2]}; }

// Two eccentricities p = 0, 15 mm; stiffnesses (N/mm) per model: pressure < rigid tip, Roark
// between, softer off centre by a factor 1 + p / 10.
void write_tables(const fs::path& dir) {
  std::ofstream fd(dir / "force_deflection.csv");
  fd << "load_radius_mm,thickness_mm,tip_radius_mm,deflection_mm,force_fem_N,force_fem_rigid_tip_N,"
        "force_roark_N\n";
  for (double p : {0.0, 15.0})
    for (int i = 0; i <= 10; ++i) {
      const double y = 0.5 * i, s = 1 + p / 10;
      fd << p << ",1.6,1.5," << y << "," << 0.20 * y / s << "," << 0.30 * y / s << "," << 0.25 * y / s
         << "\n";
    }
  std::ofstream cv(dir / "convergence.csv");
  cv << "order,refine,edge_length_mm,nodes,dofs,tets,centre_deflection_error_percent,profile_error_percent,"
        "seconds\n"
     << "1,0,4,500,1200,2000,-30,20,0.1\n1,1,2,3000,8000,16000,-12,8,1\n"
     << "2,0,4,3000,8000,2000,-2,1.5,1\n2,1,2,20000,55000,16000,-0.5,0.4,9\n";
}

TEST(CompareCharts, ReadsTheStudyTablesIntoCurves) {
  const fs::path dir = test::scratch_dir("compare_charts_read");
  write_tables(dir);
  const CompareTables t = read_compare_tables(dir);
  ASSERT_EQ(t.curves.size(), 2u);
  EXPECT_EQ(t.curves[1].load_radius_mm, 15);
  ASSERT_EQ(t.curves[1].deflection_mm.size(), 11u);
  EXPECT_NEAR(t.curves[1].fem_rigid_tip_N[10], 0.30 * 5 / 2.5, 1e-12);
  EXPECT_NEAR(t.curves[0].roark_N[4], 0.25 * 2, 1e-12);
  ASSERT_EQ(t.convergence.size(), 4u);
  EXPECT_EQ(t.convergence[3].order, 2);
  EXPECT_EQ(t.convergence[3].refine, 1);
  EXPECT_EQ(t.convergence[3].dofs, 55000);
  EXPECT_EQ(t.convergence[0].centre_error_percent, -30);
}

TEST(CompareCharts, OneChartPerEccentricityWithThreeLinesAndConvergence) {
  const fs::path dir = test::scratch_dir("compare_charts_draw");
  write_tables(dir);
  const auto files = write_compare_charts(dir, read_compare_tables(dir));
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].filename(), "force_deflection_p0_t1.6_r1.5.png");
  EXPECT_EQ(files[1].filename(), "force_deflection_p15_t1.6_r1.5.png");
  EXPECT_EQ(files[2].filename(), "convergence.png");
  for (int f = 0; f < 2; ++f) {
    const auto img = read_png(files[static_cast<size_t>(f)]);
    const int w = img.width, h = img.height;
    ASSERT_EQ(w, 900);
    for (int s = 0; s < 3; ++s) {
      const auto c = rgb(series_colour(s));
      EXPECT_GT(count_near(img, c, 60), 300) << files[static_cast<size_t>(f)] << " series " << s;
      // Rising lines: in the left third the line is in the lower half, in the right third (below
      // the legend) in the upper half.
      EXPECT_GT(count_near(img, c, 60, 0, 0, w / 3, h / 2), count_near(img, c, 60, 0, h / 2, w / 3, h));
      EXPECT_GT(count_near(img, c, 60, 2 * w / 3, h / 3, w, 3 * h / 4),
                count_near(img, c, 60, 2 * w / 3, 0, w, h / 3));
    }
  }
  const auto conv = read_png(files[2]);
  EXPECT_GT(count_near(conv, rgb(series_colour(0)), 60), 200);  // 4-node tets
  EXPECT_GT(count_near(conv, rgb(series_colour(1)), 60), 200);  // 10-node tets
}

TEST(CompareCharts, BadTablesNameFileLineAndColumn) {
  const fs::path dir = test::scratch_dir("compare_charts_bad");
  EXPECT_THROW(read_compare_tables(dir), std::invalid_argument);  // no tables
  {
    std::ofstream fd(dir / "force_deflection.csv");
    fd << "load_radius_mm,thickness_mm,tip_radius_mm,deflection_mm,force_fem_N,force_fem_rigid_tip_N,"
          "force_roark_N\n0,1.6,1.5,0,0,0,0\n0,1.6,1.5,1,nan,0.3,0.25\n";
  }
  try {
    read_compare_tables(dir);
    ADD_FAILURE() << "a non-finite force was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("force_deflection.csv:3"), std::string::npos) << m;
    EXPECT_NE(m.find("force_fem_N"), std::string::npos) << m;
  }
  {
    std::ofstream fd(dir / "force_deflection.csv");
    fd << "load_radius_mm,thickness_mm,deflection_mm\n0,1.6,0\n";
  }
  try {
    read_compare_tables(dir);
    ADD_FAILURE() << "a table without tip_radius_mm was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tip_radius_mm"), std::string::npos) << e.what();
  }
  CompareTables t;
  t.curves.push_back({0, 1.6, 1.5, {0, 1}, {0, 0.2}, {0, 0.3}, {0}});
  EXPECT_THROW(write_compare_charts(dir, t), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::render
