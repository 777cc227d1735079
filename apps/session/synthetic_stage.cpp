#include "apps/session/synthetic_stage.hpp"

#include <utility>

namespace beatsim::session {

SyntheticStage::SyntheticStage(haptic::SyntheticMembraneConfig config, haptic::RimMotion rim)
    : membrane_(config, std::move(rim)) {}

bool SyntheticStage::update(const TrackedFrame& frame, const haptic::ContactFeedback& contact,
                            std::uint64_t sequence, haptic::ContactModel& out) {
  membrane_.refresh(frame.time, contact, sequence, out);
  return true;
}

}  // namespace beatsim::session
