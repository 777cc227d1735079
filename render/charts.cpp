// render/charts.cpp
#include "render/charts.hpp"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "render/detail/png_capture.hpp"

namespace beatsim::render {
namespace fs = std::filesystem;

namespace {

vtkSmartPointer<vtkTable> make_table(const std::string& xname, const std::vector<double>& x,
                                     const std::string& yname, const std::vector<double>& y) {
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> xs, ys;
  xs->SetName(xname.c_str());
  ys->SetName(yname.c_str());
  table->AddColumn(xs);
  table->AddColumn(ys);
  table->SetNumberOfRows(static_cast<vtkIdType>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    table->SetValue(static_cast<vtkIdType>(i), 0, x[i]);
    table->SetValue(static_cast<vtkIdType>(i), 1, y[i]);
  }
  return table;
}

void check_series(const fs::path& png, const Series& s) {
  if (s.x.empty() || s.x.size() != s.y.size())
    throw std::invalid_argument(png.string() + ": series '" + s.name + "' has " + std::to_string(s.x.size()) +
                                " x and " + std::to_string(s.y.size()) + " y values (need equal, > 0)");
  for (size_t i = 0; i < s.x.size(); ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
      throw std::invalid_argument(png.string() + ": series '" + s.name + "' value " + std::to_string(i) +
                                  " is not finite");
}

// A white off-screen chart of the spec's size; the caller adds plots, then save() renders it.
struct ChartCanvas {
  vtkNew<vtkContextView> view;
  vtkNew<vtkChartXY> chart;
  ChartCanvas(const ChartSpec& spec) {
    if (spec.width < 64 || spec.height < 64 || spec.width > 8192 || spec.height > 8192)
      throw std::invalid_argument("chart size " + std::to_string(spec.width) + "x" +
                                  std::to_string(spec.height) + ": must lie in [64, 8192] pixels");
    view->GetRenderWindow()->SetOffScreenRendering(1);
    view->GetRenderWindow()->SetSize(spec.width, spec.height);
    view->GetRenderWindow()->SetMultiSamples(0);  // deterministic pixels
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    view->GetScene()->AddItem(chart);
    chart->SetTitle(spec.title);
    chart->GetTitleProperties()->SetFontSize(18);
    chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(spec.x_label);
    chart->GetAxis(vtkAxis::LEFT)->SetTitle(spec.y_label);
    chart->SetShowLegend(spec.legend);
    chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  }
  void add(const Series& s, int index) {
    const auto c = s.colour == std::array<unsigned char, 3>{0, 0, 0} ? series_colour(index) : s.colour;
    vtkPlot* plot = chart->AddPlot(s.style == SeriesStyle::points ? vtkChart::POINTS : vtkChart::LINE);
    plot->SetInputData(make_table("x", s.x, s.name, s.y), 0, 1);
    plot->SetLabel(s.name);
    plot->SetColor(c[0], c[1], c[2], 255);
    plot->SetWidth(s.style == SeriesStyle::points ? 1.0f : 2.5f);
    // vtkPlotLine is a vtkPlotPoints whose markers are off by default.
    if (auto* pts = vtkPlotPoints::SafeDownCast(plot); pts && s.style != SeriesStyle::line) {
      pts->SetMarkerStyle(vtkPlotPoints::CIRCLE);
      pts->SetMarkerSize(8);
    }
  }
  void save(const fs::path& png) {
    view->GetRenderWindow()->Render();
    detail::write_window_png(view->GetRenderWindow(), png);
  }
};

// v with the given number of decimals.
std::string fmt(int decimals, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

std::array<unsigned char, 3> series_colour(int i) {
  static constexpr std::array<std::array<unsigned char, 3>, 10> kTableau{{{31, 119, 180},
                                                                          {214, 39, 40},
                                                                          {44, 160, 44},
                                                                          {255, 127, 14},
                                                                          {148, 103, 189},
                                                                          {140, 86, 75},
                                                                          {227, 119, 194},
                                                                          {127, 127, 127},
                                                                          {188, 189, 34},
                                                                          {23, 190, 207}}};
  return kTableau[static_cast<size_t>(((i % 10) + 10) % 10)];
}

void write_xy_chart(const fs::path& png, const ChartSpec& spec, const std::vector<Series>& series) {
  if (series.empty()) throw std::invalid_argument(png.string() + ": a chart needs at least one series");
  for (const Series& s : series) check_series(png, s);
  ChartCanvas canvas(spec);
  for (size_t i = 0; i < series.size(); ++i) canvas.add(series[i], static_cast<int>(i));
  canvas.save(png);
}

Histogram make_histogram(const std::vector<double>& values, int bins) {
  if (values.empty()) throw std::invalid_argument("histogram: no values");
  if (bins < 1 || bins > 10000) throw std::invalid_argument("histogram: bins must lie in [1, 10000]");
  for (double v : values)
    if (!std::isfinite(v)) throw std::invalid_argument("histogram: a value is not finite");
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  Histogram h;
  h.lo = *mn;
  h.hi = *mx > *mn ? *mx : *mn + 1;  // one value: a unit-wide range
  h.counts.assign(static_cast<size_t>(bins), 0);
  const double w = (h.hi - h.lo) / bins;
  for (double v : values) {
    const int b = std::min(bins - 1, static_cast<int>((v - h.lo) / w));
    ++h.counts[static_cast<size_t>(b)];
  }
  return h;
}

void write_histogram(const fs::path& png, const ChartSpec& spec, const std::vector<double>& values,
                     int bins) {
  Histogram h;
  try {
    h = make_histogram(values, bins);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(png.string() + ": " + e.what());
  }
  ChartCanvas canvas(spec);
  std::vector<double> x, y;
  for (size_t i = 0; i < h.counts.size(); ++i) {
    x.push_back(h.bin_centre(static_cast<int>(i)));
    y.push_back(h.counts[i]);
  }
  vtkPlot* bar = canvas.chart->AddPlot(vtkChart::BAR);
  bar->SetInputData(make_table("bin", x, "count", y), 0, 1);
  bar->SetLabel("count");
  const auto c = series_colour(0);
  bar->SetColor(c[0], c[1], c[2], 255);
  canvas.chart->SetBarWidthFraction(0.95f);
  canvas.save(png);
}

void write_force_deflection_chart(const fs::path& png, const ForceDeflection& d, const std::string& title) {
  std::vector<Series> s;
  if (!d.fem_N.empty()) s.push_back({"FEM from vision", d.deflection_mm, d.fem_N, SeriesStyle::line, {}});
  if (!d.roark_N.empty())
    s.push_back({"Roark from vision", d.deflection_mm, d.roark_N, SeriesStyle::line, {}});
  if (!d.sensor_N.empty())
    s.push_back({"force sensor", d.sensor_deflection_mm, d.sensor_N, SeriesStyle::points, {}});
  write_xy_chart(png, {title, "deflection (mm)", "force (N)"}, s);
}

std::vector<fs::path> write_trajectory_charts(const fs::path& stem, const std::vector<double>& t,
                                              const Eigen::MatrixX3d& tracked,
                                              const Eigen::MatrixX3d& reference,
                                              const std::vector<std::uint8_t>& valid,
                                              const std::string& reference_name) {
  const auto k = static_cast<Eigen::Index>(t.size());
  if (reference_name.empty())
    throw std::invalid_argument(stem.string() + ": the reference series needs a name");
  if (tracked.rows() != k || reference.rows() != k || (!valid.empty() && valid.size() != t.size()))
    throw std::invalid_argument(stem.string() + ": trajectory of " + std::to_string(k) + " times has " +
                                std::to_string(tracked.rows()) + " tracked, " +
                                std::to_string(reference.rows()) + " reference rows and " +
                                std::to_string(valid.size()) + " validity flags");
  std::vector<fs::path> out;
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a) {
    Series ref{reference_name, t, {}, SeriesStyle::line, {}};
    Series trk{"tracked", {}, {}, SeriesStyle::points, {}};
    for (Eigen::Index i = 0; i < k; ++i) {
      ref.y.push_back(reference(i, a));
      if (valid.empty() || valid[static_cast<size_t>(i)]) {
        trk.x.push_back(t[static_cast<size_t>(i)]);
        trk.y.push_back(tracked(i, a));
      }
    }
    const fs::path png = stem.string() + "_" + axes[a] + ".png";
    std::vector<Series> s{ref};
    if (!trk.x.empty()) s.push_back(trk);
    write_xy_chart(
        png, {std::string("Trajectory, ") + axes[a] + " axis", "time (s)", std::string(1, axes[a]) + " (mm)"},
        s);
    out.push_back(png);
  }
  return out;
}

void write_haptic_timing_histogram(const fs::path& png, const std::vector<double>& period_ms) {
  if (period_ms.empty()) throw std::invalid_argument(png.string() + ": no haptic periods");
  std::vector<double> sorted = period_ms;
  std::sort(sorted.begin(), sorted.end());
  const double mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(sorted.size());
  const double p99 =
      sorted[std::min(sorted.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(sorted.size())))];
  const std::string title = "Haptic loop period: mean " + fmt(3, mean) + " ms, p99 " + fmt(3, p99) +
                            " ms, max " + fmt(3, sorted.back()) + " ms";
  write_histogram(png, {title, "period (ms)", "count", 900, 600, false}, period_ms, 50);
}

void write_force_time_chart(const fs::path& png, const std::vector<Series>& force_N, double safe_limit_N,
                            const std::string& title) {
  std::vector<Series> s = force_N;
  if (s.empty()) throw std::invalid_argument(png.string() + ": no force series");
  if (std::isfinite(safe_limit_N)) {
    double t0 = s[0].x.empty() ? 0 : s[0].x.front(), t1 = t0;
    for (const Series& f : s)
      for (double x : f.x) t0 = std::min(t0, x), t1 = std::max(t1, x);
    s.push_back({"safe limit " + fmt(2, safe_limit_N) + " N",
                 {t0, t1},
                 {safe_limit_N, safe_limit_N},
                 SeriesStyle::line,
                 {64, 64, 64}});
  }
  write_xy_chart(png, {title, "time (s)", "force magnitude (N)"}, s);
}

}  // namespace beatsim::render
