// beatsim report: a training-session report (report.md + plots); several sessions side by side.
#ifdef BEATSIM_WITH_VTK
#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "render/session.hpp"
#include "render/session_report.hpp"

namespace beatsim::app {
namespace {

struct ReportArgs {
  std::vector<std::string> sessions;
  std::string out;
  double safe_limit = 1.5;
};

void run(const ReportArgs& a) {
  std::vector<render::SessionLog> logs;
  for (const auto& s : a.sessions) logs.push_back(render::read_session_log(s));
  const render::ReportFiles r = render::write_session_report(a.out, logs, a.safe_limit);
  std::cout << "session,peak_force_N,time_above_limit_s,contact_time_s,path_length_mm,duration_s\n";
  for (size_t i = 0; i < logs.size(); ++i) {
    const auto& m = r.metrics[i];
    std::cout << a.sessions[i] << "," << m.peak_force_N << "," << m.time_above_limit_s << ","
              << m.contact_time_s << "," << m.path_length_mm << "," << m.duration_s << "\n";
  }
  std::cerr << "report: wrote " << r.markdown.string() << ", " << r.force_plot.string() << ", "
            << r.path_plot.string() << "\n";
}

const Command command(80, [](CLI::App& root) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "report",
      "Session report for instructor and trainee: report.md with peak force (N), time above the safe\n"
      "limit (s), contact time (s), stylus path length (mm), plus force.png (force over time with the\n"
      "limit) and path.png (stylus path from above). Give two or more sessions to compare them in one\n"
      "table and overlaid plots. Prints the metrics as CSV. Plots need an X server (xvfb-run).\n"
      "A SESSION is a session directory or a per-tick CSV file (also the haptic session --log).\n"
      "Example: xvfb-run -a beatsim report sessions/day1 sessions/day5 -o report --safe-limit 1.5");
  cmd->add_option("SESSION", args->sessions, "Session directories (session.csv inside) or CSV logs")
      ->required();
  cmd->add_option("-o,--out", args->out, "Output directory")->required();
  cmd->add_option("--safe-limit", args->safe_limit, "Safe force on tissue, N")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
#endif  // BEATSIM_WITH_VTK
