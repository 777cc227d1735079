// apps/session/tick_log.hpp
// The session's per-tick log (`session --log`, `view --offscreen --record DIR`'s session.csv): one
// CSV row per servo tick. This writer owns the schema: tick_log_columns() names the columns in
// order (units in their suffixes: s, mm, N, us), and replay/report read the file by these names.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "haptic/pipeline.hpp"

namespace beatsim::session {

// time_s, stylus_{x,y,z}_mm, proxy_{x,y,z}_mm, contact, depth_mm, force_{x,y,z}_N (sent to the
// device), requested_{x,y,z}_N (before safety), model_age_s (-1: no model), model_sequence,
// watchdog, lateness_us, compute_us, paper_collision, roark_force (0/1: what the tick ran).
const std::vector<std::string>& tick_log_columns();
void write_tick_log_header(std::ostream& out);
// One row; formats into a stack buffer (the logger thread, not the servo loop, calls it).
void write_tick_log_row(std::ostream& out, const haptic::HapticSample& sample);

}  // namespace beatsim::session
