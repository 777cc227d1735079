// Charts rendered off screen to PNG, checked by pixels: size, not blank, the series' colours drawn
// where the data says (line rising left to right), histogram bars tallest where the data peaks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "render/charts.hpp"
#include "tests/render/png_checks.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;
using test::count_near;
using test::read_png;

std::array<int, 3> rgb(std::array<unsigned char, 3> c) { return {c[0], c[1], c[2]}; }

TEST(Charts, LineChartDrawsEachSeries) {
  const fs::path dir = test::scratch_dir("charts_line");
  Series rising{"rising", {}, {}, SeriesStyle::line, {}};
  Series falling{"falling", {}, {}, SeriesStyle::line, {}};
  for (int i = 0; i <= 50; ++i) {
    rising.x.push_back(i * 0.1);
    rising.y.push_back(i * 0.1);
    falling.x.push_back(i * 0.1);
    falling.y.push_back(5 - i * 0.1);
  }
  write_xy_chart(dir / "lines.png", {"Two lines", "x (mm)", "y (N)", 640, 480}, {rising, falling});
  const auto img = read_png(dir / "lines.png");
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  const int white = count_near(img, {255, 255, 255}, 6);
  EXPECT_LT(white, img.width * img.height);  // not blank
  EXPECT_GT(white, img.width * img.height / 2);
  const auto blue = rgb(series_colour(0)), red = rgb(series_colour(1));
  EXPECT_GT(count_near(img, blue, 60), 200);
  EXPECT_GT(count_near(img, red, 60), 200);
  // The rising line sits low on the left and high on the right (image rows from the bottom).
  const int w = img.width, h = img.height;
  EXPECT_GT(count_near(img, blue, 60, 0, 0, w / 3, h / 2), count_near(img, blue, 60, 0, h / 2, w / 3, h));
  EXPECT_GT(count_near(img, blue, 60, 2 * w / 3, h / 2, w, h),
            count_near(img, blue, 60, 2 * w / 3, 0, w, h / 2));
  EXPECT_GT(count_near(img, red, 60, 0, h / 2, w / 3, h), count_near(img, red, 60, 0, 0, w / 3, h / 2));
}

TEST(Charts, HistogramBinsAndBars) {
  const fs::path dir = test::scratch_dir("charts_hist");
  std::mt19937 rng(3);
  std::normal_distribution<double> N(1.0, 0.05);
  std::vector<double> v(5000);
  for (double& x : v) x = N(rng);
  const Histogram h = make_histogram(v, 20);
  int total = 0, peak = 0;
  for (size_t i = 0; i < h.counts.size(); ++i) {
    total += h.counts[i];
    if (h.counts[i] > h.counts[static_cast<size_t>(peak)]) peak = static_cast<int>(i);
  }
  EXPECT_EQ(total, 5000);
  EXPECT_NEAR(h.bin_centre(peak), 1.0, 0.05);
  write_haptic_timing_histogram(dir / "timing.png", v);
  const auto img = read_png(dir / "timing.png");
  ASSERT_EQ(img.width, 900);
  const auto blue = rgb(series_colour(0));
  const int bars = count_near(img, blue, 30);
  EXPECT_GT(bars, 5000);
  // Bars peak in the middle: more bar pixels in the central third than in the outer thirds.
  const int w = img.width, hh = img.height;
  EXPECT_GT(count_near(img, blue, 30, w / 3, 0, 2 * w / 3, hh),
            count_near(img, blue, 30, 0, 0, w / 3, hh) + count_near(img, blue, 30, 2 * w / 3, 0, w, hh));
  EXPECT_THROW(make_histogram({}, 10), std::invalid_argument);
  EXPECT_THROW(make_histogram({1.0, NAN}, 10), std::invalid_argument);
}

TEST(Charts, ConcreteChartsWriteTheirFiles) {
  const fs::path dir = test::scratch_dir("charts_concrete");
  ForceDeflection fd;
  for (int i = 0; i <= 10; ++i) {
    fd.deflection_mm.push_back(0.5 * i);
    fd.fem_N.push_back(0.21 * i);
    fd.roark_N.push_back(0.2 * i);
    fd.sensor_deflection_mm.push_back(0.5 * i);
    fd.sensor_N.push_back(0.2 * i + 0.01 * std::sin(i));
  }
  write_force_deflection_chart(dir / "fd.png", fd);
  const auto img = read_png(dir / "fd.png");
  EXPECT_GT(count_near(img, rgb(series_colour(0)), 60), 100);  // FEM
  EXPECT_GT(count_near(img, rgb(series_colour(2)), 60), 50);   // sensor points

  std::vector<double> t;
  Eigen::MatrixX3d cmd(100, 3), trk(100, 3);
  std::vector<std::uint8_t> valid(100, 1);
  for (int i = 0; i < 100; ++i) {
    t.push_back(i / 30.0);
    cmd.row(i) << 10 * std::cos(t.back()), 10 * std::sin(t.back()),
        10 * (std::cos(t.back()) + std::sin(t.back()));
    trk.row(i) = cmd.row(i) + Eigen::RowVector3d(0.2, -0.1, 0.3);
    valid[static_cast<size_t>(i)] = i % 10 != 0;
  }
  const auto files = write_trajectory_charts(dir / "traj", t, trk, cmd, valid);
  ASSERT_EQ(files.size(), 3u);
  for (const auto& f : files) EXPECT_GT(count_near(read_png(f), rgb(series_colour(0)), 60), 200) << f;

  // The reference series carries the caller's name: only the legend differs between the two.
  const auto truth = write_trajectory_charts(dir / "truth", t, trk, cmd, valid, "true surface");
  const auto a = read_png(files[0]), b = read_png(truth[0]);
  int differ = 0, differ_outside_legend = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      if (test::distance(a.at(x, y), b.at(x, y)) > 0) {
        ++differ;
        differ_outside_legend += x < a.width / 2 || y < a.height / 2;  // legend: top right
      }
  EXPECT_GT(differ, 20);
  EXPECT_EQ(differ_outside_legend, 0);
  EXPECT_THROW(write_trajectory_charts(dir / "unnamed", t, trk, cmd, valid, ""), std::invalid_argument);

  write_force_time_chart(dir / "force.png",
                         {{"session", t, std::vector<double>(100, 1.0), SeriesStyle::line, {}}}, 2.0);
  EXPECT_GT(count_near(read_png(dir / "force.png"), {64, 64, 64}, 30), 100);  // the limit line

  EXPECT_THROW(write_xy_chart(dir / "bad.png", {}, {{"short", {1, 2}, {1}, SeriesStyle::line, {}}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
}

}  // namespace
}  // namespace beatsim::render
