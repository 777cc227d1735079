// haptic/igtl/session_feed.hpp
// What a session hands the OpenIGTLink server, in one call per value it already has: the servo
// tick's record (from the thread that drains the per-tick log, so the servo thread itself pays
// nothing) and the contact model of each refresh.
#pragma once

#include "haptic/contact_model.hpp"
#include "haptic/igtl/server.hpp"
#include "haptic/pipeline.hpp"

namespace beatsim::igtl {

struct Rates {
  double servo_hz = 0, vision_hz = 0, fem_hz = 0;  // measured, Hz
};

// TRANSFORM "Tool" at the stylus (identity orientation: HapticSample carries none), POINT
// "Contact" at the proxy when in contact, STRING "Status" with the force, depth, modes and rates.
void publish_sample(Server& server, const haptic::HapticSample& sample, const Rates& rates);

// POLYDATA "Surface": the model's surface (positions at the solve, mm) when the model is valid.
void publish_model(Server& server, const haptic::ContactModel& model);

}  // namespace beatsim::igtl
