// render/compare_charts.cpp
#include "render/compare_charts.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

#include "render/charts.hpp"
#include "render/detail/csv_table.hpp"

namespace beatsim::render {
namespace fs = std::filesystem;

namespace {

// A number for a file name: 1.6 -> "1.6", 10 -> "10".
std::string tag(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

CompareTables read_compare_tables(const fs::path& dir) {
  CompareTables out;
  const detail::CsvTable fd = detail::read_csv_table(dir / "force_deflection.csv");
  const auto& p = fd.column("load_radius_mm");
  const auto& t = fd.column("thickness_mm");
  const auto& r = fd.column("tip_radius_mm");
  const auto& y = fd.column("deflection_mm");
  const auto& fp = fd.column("force_fem_N");
  const auto& fr = fd.column("force_fem_rigid_tip_N");
  const auto& fk = fd.column("force_roark_N");
  std::map<std::tuple<double, double, double>, std::size_t> index;  // configuration -> curve
  for (std::size_t i = 0; i < fd.rows(); ++i) {
    const auto key = std::make_tuple(t[i], r[i], p[i]);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, out.curves.size()).first;
      out.curves.push_back({p[i], t[i], r[i], {}, {}, {}, {}});
    }
    CompareCurve& c = out.curves[it->second];
    c.deflection_mm.push_back(y[i]);
    c.fem_pressure_N.push_back(fp[i]);
    c.fem_rigid_tip_N.push_back(fr[i]);
    c.roark_N.push_back(fk[i]);
  }
  if (out.curves.empty()) throw std::invalid_argument(fd.file.string() + ": no rows");
  if (fs::exists(dir / "convergence.csv")) {
    const detail::CsvTable cv = detail::read_csv_table(dir / "convergence.csv");
    const auto& order = cv.column("order");
    const auto& refine = cv.column("refine");
    const auto& dofs = cv.column("dofs");
    const auto& ce = cv.column("centre_deflection_error_percent");
    const auto& pe = cv.column("profile_error_percent");
    for (std::size_t i = 0; i < cv.rows(); ++i)
      out.convergence.push_back({static_cast<int>(std::lround(order[i])),
                                 static_cast<int>(std::lround(refine[i])), dofs[i], ce[i], pe[i]});
  }
  return out;
}

std::vector<fs::path> write_compare_charts(const fs::path& dir, const CompareTables& tables) {
  std::vector<fs::path> files;
  for (const CompareCurve& c : tables.curves) {
    const std::size_t n = c.deflection_mm.size();
    const fs::path png = dir / ("force_deflection_p" + tag(c.load_radius_mm) + "_t" + tag(c.thickness_mm) +
                                "_r" + tag(c.tip_radius_mm) + ".png");
    if (n == 0 || c.fem_pressure_N.size() != n || c.fem_rigid_tip_N.size() != n || c.roark_N.size() != n)
      throw std::invalid_argument(png.string() + ": a curve needs one force of each model per deflection");
    const std::string title = "Force vs deflection, p = " + tag(c.load_radius_mm) +
                              " mm (t = " + tag(c.thickness_mm) + " mm, tip r = " + tag(c.tip_radius_mm) +
                              " mm)";
    write_xy_chart(
        png, {title, "deflection under the load (mm)", "force (N)"},
        {{"FEM, pressure on the tip patch", c.deflection_mm, c.fem_pressure_N, SeriesStyle::line_points, {}},
         {"FEM, rigid flat tip", c.deflection_mm, c.fem_rigid_tip_N, SeriesStyle::line_points, {}},
         {"Roark eq. 4.1", c.deflection_mm, c.roark_N, SeriesStyle::line, {}}});
    files.push_back(png);
  }
  if (!tables.convergence.empty()) {
    std::map<int, std::pair<Series, Series>> by_order;  // order -> (centre, profile)
    for (const ConvergencePoint& q : tables.convergence) {
      auto& [centre, profile] = by_order[q.order];
      if (centre.name.empty()) {
        const std::string o = q.order == 1   ? "4-node"
                              : q.order == 2 ? "10-node"
                                             : "order " + std::to_string(q.order);
        centre = {o + " tets, centre error", {}, {}, SeriesStyle::line_points, {}};
        profile = {o + " tets, profile error", {}, {}, SeriesStyle::points, {}};
      }
      if (!(q.dofs > 0))
        throw std::invalid_argument((dir / "convergence.png").string() +
                                    ": a convergence row has no unknowns");
      centre.x.push_back(std::log10(q.dofs));
      centre.y.push_back(std::abs(q.centre_error_percent));
      profile.x.push_back(std::log10(q.dofs));
      profile.y.push_back(std::abs(q.profile_error_percent));
    }
    std::vector<Series> s;
    int k = 0;
    for (auto& [order, pair] : by_order) {
      pair.first.colour = pair.second.colour = series_colour(k++);
      s.push_back(pair.first);
      s.push_back(pair.second);
    }
    // vtkChartXY's log axis drew no plots here (VTK 9.1): the x values are log10 themselves.
    const ChartSpec spec{"Convergence at p = 0: |FEM - Roark| deflection error",
                         "log10 of the unknowns (dofs)", "|error| (%)"};
    const fs::path png = dir / "convergence.png";
    write_xy_chart(png, spec, s);
    files.push_back(png);
  }
  return files;
}

}  // namespace beatsim::render
