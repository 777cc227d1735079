#include "haptic/igtl/session_feed.hpp"

#include "haptic/modes.hpp"

namespace beatsim::igtl {

void publish_sample(Server& server, const haptic::HapticSample& sample, const Rates& rates) {
  server.publish_tool(sample.stylus, Eigen::Quaterniond::Identity(), sample.time);
  server.publish_contact(sample.proxy, sample.contact, sample.time);
  Status s;
  s.time = sample.time;
  s.force = sample.force;
  s.contact = sample.contact;
  s.depth_mm = sample.depth;
  s.set_modes(haptic::to_string(sample.collision), haptic::to_string(sample.force_source));
  s.watchdog = sample.watchdog;
  s.servo_hz = rates.servo_hz;
  s.vision_hz = rates.vision_hz;
  s.fem_hz = rates.fem_hz;
  s.model_age_s = sample.model_age;
  server.publish_status(s);
}

void publish_model(Server& server, const haptic::ContactModel& model) {
  if (model.valid) server.publish_surface(model.surface.positions, model.surface.triangles, model.time);
}

}  // namespace beatsim::igtl
