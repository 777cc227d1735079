// The session recording `replay` and `report` read (render/session.hpp): the session CSV as a
// bare file, then the metrics both commands print.
#include <cmath>

#include "render/session.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace beatsim::fuzz {

void session_csv(const std::uint8_t* data, std::size_t size) {
  const auto file = write_input(as_text(data, size), "session.csv");
  render::SessionLog log;
  try {
    log = render::read_session_log(file);
  } catch (const std::invalid_argument&) {
    return;
  }
  require(!log.samples.empty(), "accepted a session with no samples");
  for (std::size_t i = 1; i < log.samples.size(); ++i)
    require(log.samples[i].t > log.samples[i - 1].t, "accepted times that do not increase");
  const render::SessionMetrics m = render::session_metrics(log, 3.0);
  // Finite samples may sum to infinity near DBL_MAX; never to NaN.
  for (double v : {m.duration_s, m.peak_force_N, m.peak_time_s, m.time_above_limit_s, m.contact_time_s,
                   m.mean_contact_force_N, m.path_length_mm})
    require(!std::isnan(v), "a metric of an accepted session is NaN");
  std::vector<double> times;
  for (const auto& s : log.samples) times.push_back(s.t);
  for (double t : {-1.0, log.samples.front().t, 0.5 * (log.samples.front().t + log.samples.back().t), 1e300})
    require(render::frame_at(times, t) < times.size(), "frame_at out of range");
}

}  // namespace beatsim::fuzz
