// render/charts.hpp
// Plots to PNG with VTK's chart classes (vtkChartXY in an off-screen vtkContextView): line and
// scatter plots of plain series with a title, axis labels carrying units and a legend, and
// histograms. The concrete charts the study and session commands need are at the bottom.
// Rendering needs an X server (run under xvfb-run). Throws std::invalid_argument naming the file
// and the series for empty, mismatched or non-finite data; std::runtime_error when writing fails.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace beatsim::render {

enum class SeriesStyle { line, points, line_points };  // line_points: a line with a marker per value

struct Series {
  std::string name;  // legend entry
  std::vector<double> x, y;
  SeriesStyle style = SeriesStyle::line;
  std::array<unsigned char, 3> colour{0, 0, 0};  // RGB; all zero picks series_colour(index)
};

struct ChartSpec {
  std::string title;
  std::string x_label;  // with units, e.g. "deflection (mm)"
  std::string y_label;
  int width = 900;  // pixels
  int height = 600;
  bool legend = true;
};

// The default palette (Tableau 10): distinct on white, the colour of series i.
std::array<unsigned char, 3> series_colour(int i);

// One PNG with every series on the same axes.
void write_xy_chart(const std::filesystem::path& png, const ChartSpec& spec,
                    const std::vector<Series>& series);

struct Histogram {
  double lo = 0, hi = 0;    // range covered by the bins
  std::vector<int> counts;  // bins of equal width (hi - lo) / counts.size()
  double bin_centre(int i) const { return lo + (i + 0.5) * (hi - lo) / static_cast<double>(counts.size()); }
};
// Equal-width bins over [min, max] of the values (the maximum falls in the last bin).
Histogram make_histogram(const std::vector<double>& values, int bins);
// Bar chart of make_histogram(values, bins), drawn in series_colour(0).
void write_histogram(const std::filesystem::path& png, const ChartSpec& spec,
                     const std::vector<double>& values, int bins = 40);

// --- Charts the other commands need -------------------------------------------------------

// Force versus deflection: FEM from vision, Roark from vision (lines, over deflection_mm), and the
// force sensor (points at sensor_deflection_mm). Any of the three may be empty.
struct ForceDeflection {
  std::vector<double> deflection_mm;
  std::vector<double> fem_N, roark_N;
  std::vector<double> sensor_deflection_mm, sensor_N;
};
void write_force_deflection_chart(const std::filesystem::path& png, const ForceDeflection& data,
                                  const std::string& title = "Force versus deflection");

// Tracked versus reference trajectory, one PNG per axis: <stem>_x.png, _y.png, _z.png.
// time_s: #k; tracked, reference: #k by 3 (mm); tracked rows with valid[i] == 0 are left out.
// reference_name is the reference line's legend entry: what it is ("commanded" robot path,
// "true surface" of a twin, "recorded robot" ...). Returns the three files.
std::vector<std::filesystem::path> write_trajectory_charts(const std::filesystem::path& stem,
                                                           const std::vector<double>& time_s,
                                                           const Eigen::MatrixX3d& tracked,
                                                           const Eigen::MatrixX3d& reference,
                                                           const std::vector<std::uint8_t>& valid = {},
                                                           const std::string& reference_name = "commanded");

// Histogram of haptic servo periods (ms); the title carries mean, p99 and max.
void write_haptic_timing_histogram(const std::filesystem::path& png, const std::vector<double>& period_ms);

// Force magnitude over time with the safe limit as a second line (omitted when not finite).
// Several sessions may be overlaid: one Series each (x time s, y force N).
void write_force_time_chart(const std::filesystem::path& png, const std::vector<Series>& force_N,
                            double safe_limit_N, const std::string& title = "Force on tissue");

}  // namespace beatsim::render
