// render/session_report.cpp
#include "render/session_report.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "render/charts.hpp"

namespace beatsim::render {
namespace fs = std::filesystem;

namespace {
std::string num(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string name_of(const SessionLog& s) {
  const fs::path p = s.dir.filename().empty() ? s.dir.parent_path().filename() : s.dir.filename();
  return p.empty() ? std::string("session") : p.string();
}
}  // namespace

ReportFiles write_session_report(const fs::path& out_dir, const std::vector<SessionLog>& sessions,
                                 double safe_limit_N) {
  if (sessions.empty()) throw std::invalid_argument("report: no sessions given");
  if (!(safe_limit_N > 0) || !std::isfinite(safe_limit_N))
    throw std::invalid_argument("report: --safe-limit must be a positive force in N");
  fs::create_directories(out_dir);
  ReportFiles out{out_dir / "report.md", out_dir / "force.png", out_dir / "path.png", {}};

  std::vector<Series> force, path;
  for (size_t k = 0; k < sessions.size(); ++k) {
    const SessionLog& s = sessions[k];
    out.metrics.push_back(session_metrics(s, safe_limit_N));
    // At most ~4000 plotted points per session, each the largest force of its stretch of
    // samples, so short spikes above the limit stay visible.
    const size_t step = std::max<size_t>(1, s.samples.size() / 4000);
    Series f{name_of(s), {}, {}, SeriesStyle::line, series_colour(static_cast<int>(k == 0 ? 0 : k + 1))};
    Series p{name_of(s), {}, {}, SeriesStyle::line, f.colour};
    for (size_t i = 0; i < s.samples.size(); i += step) {
      double peak = 0;
      for (size_t j = i; j < std::min(s.samples.size(), i + step); ++j)
        peak = std::max(peak, s.samples[j].force.norm());
      f.x.push_back(s.samples[i].t);
      f.y.push_back(peak);
      p.x.push_back(s.samples[i].stylus.x());
      p.y.push_back(s.samples[i].stylus.y());
    }
    force.push_back(f);
    path.push_back(p);
  }
  write_force_time_chart(out.force_plot, force, safe_limit_N, "Force on tissue over time");
  write_xy_chart(out.path_plot, {"Stylus path seen from above", "x (mm)", "y (mm)"}, path);

  std::ofstream md(out.markdown);
  if (!md) throw std::runtime_error(out.markdown.string() + ": cannot write");
  md << "# Training session report\n\n";
  md << "Safe force limit: " << num(safe_limit_N, 2) << " N.\n\n";
  md << "| metric |";
  for (const auto& s : sessions) md << " " << name_of(s) << " |";
  md << "\n|---|";
  for (size_t k = 0; k < sessions.size(); ++k) md << "---:|";
  md << "\n";
  auto row = [&](const std::string& label, auto get) {
    md << "| " << label << " |";
    for (const SessionMetrics& m : out.metrics) md << " " << get(m) << " |";
    md << "\n";
  };
  row("duration (s)", [](const SessionMetrics& m) { return num(m.duration_s, 2); });
  row("samples", [](const SessionMetrics& m) { return std::to_string(m.samples); });
  row("peak force (N)", [](const SessionMetrics& m) { return num(m.peak_force_N, 3); });
  row("time of peak (s)", [](const SessionMetrics& m) { return num(m.peak_time_s, 3); });
  row("time above safe limit (s)", [](const SessionMetrics& m) { return num(m.time_above_limit_s, 3); });
  row("safe-limit crossings", [](const SessionMetrics& m) { return std::to_string(m.limit_crossings); });
  row("contact time (s)", [](const SessionMetrics& m) { return num(m.contact_time_s, 3); });
  row("mean force in contact (N)", [](const SessionMetrics& m) { return num(m.mean_contact_force_N, 3); });
  row("stylus path length (mm)", [](const SessionMetrics& m) { return num(m.path_length_mm, 1); });
  md << "\n![Force over time](" << out.force_plot.filename().string() << ")\n\n";
  md << "![Stylus path](" << out.path_plot.filename().string() << ")\n\n";
  md << "Sessions:\n\n";
  for (const auto& s : sessions) {
    md << "- `" << name_of(s) << "`: " << fs::absolute(s.dir).string();
    for (const auto& [k, v] : s.meta) md << "; " << k << " = " << v;
    md << "\n";
  }
  md << "\nTime above the limit and contact time count each sample until the next one "
        "(sample and hold); the path length is the stylus polyline length.\n";
  if (!md) throw std::runtime_error(out.markdown.string() + ": write failed");
  return out;
}

}  // namespace beatsim::render
