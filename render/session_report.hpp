// render/session_report.hpp
// The session report an instructor reads: report.md with peak force, time above the safe limit,
// contact time, path length (one column per session, so sessions compare side by side) and
// plots (force over time, stylus path seen from above). Needs an X server for the plots.
#pragma once

#include <filesystem>
#include <vector>

#include "render/session.hpp"

namespace beatsim::render {

struct ReportFiles {
  std::filesystem::path markdown, force_plot, path_plot;
  std::vector<SessionMetrics> metrics;  // one per session, in order
};

// Writes out_dir/report.md, force.png and path.png. safe_limit_N > 0. Session names are the
// directory names. Throws std::invalid_argument for no sessions or a bad limit.
ReportFiles write_session_report(const std::filesystem::path& out_dir,
                                 const std::vector<SessionLog>& sessions, double safe_limit_N);

}  // namespace beatsim::render
