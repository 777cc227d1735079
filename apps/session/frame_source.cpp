#include "apps/session/frame_source.hpp"

namespace beatsim::session {

void StampedFrames::track(std::uint64_t k, double t, TrackedFrame& frame) {
  frame.time = t;
  frame.sequence = k;
  frame.valid = true;
  frame.points.clear();
  frame.point_valid.clear();
}

std::string StampedFrames::name() const { return "scripted motion: frames stamped at the camera rate"; }

}  // namespace beatsim::session
