// apps/session/synthetic_stage.hpp
// haptic::SyntheticMembrane (the servo core's fast stand-in for fem) as a session's model stage
// (`session --vision scripted --model synthetic`): its rim moves by the scripted motion at the
// frame's time stamp.
#pragma once

#include <cstdint>
#include <string>

#include "apps/session/model_stage.hpp"
#include "haptic/synthetic_membrane.hpp"

namespace beatsim::session {

class SyntheticStage final : public ModelStage {
 public:
  SyntheticStage(haptic::SyntheticMembraneConfig config, haptic::RimMotion rim);
  bool update(const TrackedFrame& frame, const haptic::ContactFeedback& contact, std::uint64_t sequence,
              haptic::ContactModel& out) override;
  std::string name() const override { return membrane_.name(); }
  const haptic::SyntheticMembrane& membrane() const { return membrane_; }

 private:
  haptic::SyntheticMembrane membrane_;
};

}  // namespace beatsim::session
