#include "apps/session/tick_log.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>

namespace beatsim::session {

const std::vector<std::string>& tick_log_columns() {
  static const std::vector<std::string> columns{
      "time_s",        "stylus_x_mm",   "stylus_y_mm",     "stylus_z_mm", "proxy_x_mm",     "proxy_y_mm",
      "proxy_z_mm",    "contact",       "depth_mm",        "force_x_N",   "force_y_N",      "force_z_N",
      "requested_x_N", "requested_y_N", "requested_z_N",   "model_age_s", "model_sequence", "watchdog",
      "lateness_us",   "compute_us",    "paper_collision", "roark_force"};
  return columns;
}

void write_tick_log_header(std::ostream& out) {
  const auto& c = tick_log_columns();
  for (std::size_t i = 0; i < c.size(); ++i) out << (i ? "," : "") << c[i];
  out << "\n";
}

void write_tick_log_row(std::ostream& out, const haptic::HapticSample& s) {
  char line[512];
  const int n =
      std::snprintf(line, sizeof line,
                    "%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.6f,%llu,%d,%."
                    "1f,%.2f,%d,%d\n",
                    s.time, s.stylus.x(), s.stylus.y(), s.stylus.z(), s.proxy.x(), s.proxy.y(), s.proxy.z(),
                    s.contact ? 1 : 0, s.depth, s.force.x(), s.force.y(), s.force.z(), s.requested.x(),
                    s.requested.y(), s.requested.z(), std::isfinite(s.model_age) ? s.model_age : -1.0,
                    static_cast<unsigned long long>(s.model_sequence), s.watchdog ? 1 : 0, s.lateness_us,
                    s.compute_us, s.collision == haptic::CollisionMode::paper ? 1 : 0,
                    s.force_source == haptic::ForceSource::roark ? 1 : 0);
  out.write(line, n);
}

}  // namespace beatsim::session
