// apps/session/model_stage.hpp
// The model side of a session (the FEM stage): fills a contact model for a tracked frame with the
// latest haptic contact. Runs in the model thread at the FEM rate; may allocate.
#pragma once

#include <cstdint>
#include <string>

#include "apps/session/frame_source.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/pipeline.hpp"

namespace beatsim::session {

class ModelStage {
 public:
  virtual ~ModelStage() = default;
  // One refresh for a tracked frame (called for valid frames only) and the newest haptic contact.
  // Stages driven by vision take the frame's points as boundary conditions; stages with a scripted
  // boundary motion take the frame's time stamp. Returns false when the stage rejects the frame
  // (e.g. the FEM flags an absurd jump): out is then not published and the last good model stays
  // in force.
  virtual bool update(const TrackedFrame& frame, const haptic::ContactFeedback& contact,
                      std::uint64_t sequence, haptic::ContactModel& out) = 0;
  virtual std::string name() const = 0;
};

}  // namespace beatsim::session
