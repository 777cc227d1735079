// haptic/model_stage.hpp
// The model side of a session (the FEM stage): fills a contact model for a tracked frame at time t
// with the latest haptic contact. Runs in the model thread at the FEM rate; may allocate.
#pragma once

#include <cstdint>
#include <string>

#include "haptic/contact_model.hpp"
#include "haptic/pipeline.hpp"

namespace beatsim::haptic {

class ModelStage {
 public:
  virtual ~ModelStage() = default;
  virtual void refresh(double t, const ContactFeedback& contact, std::uint64_t sequence,
                       ContactModel& out) = 0;
  virtual std::string name() const = 0;
};

}  // namespace beatsim::haptic
