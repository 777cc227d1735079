// haptic/model_stage.hpp
// The model side of a session (the FEM stage): fills a contact model for a tracked frame with the
// latest haptic contact. Runs in the model thread at the FEM rate; may allocate.
#pragma once

#include <cstdint>
#include <string>

#include "haptic/contact_model.hpp"
#include "haptic/frame_source.hpp"
#include "haptic/pipeline.hpp"

namespace beatsim::haptic {

class ModelStage {
 public:
  virtual ~ModelStage() = default;
  // A refresh at time t with the boundary given by the stage's own scripted motion.
  virtual void refresh(double t, const ContactFeedback& contact, std::uint64_t sequence,
                       ContactModel& out) = 0;
  // A refresh for a tracked frame (only called for valid frames). Stages driven by vision use the
  // frame's points as boundary conditions; the default uses the time stamp only. Returns false
  // when the stage rejects the frame (e.g. the FEM flags an absurd jump): out is then not
  // published and the last good model stays in force.
  virtual bool update(const TrackedFrame& frame, const ContactFeedback& contact, std::uint64_t sequence,
                      ContactModel& out) {
    refresh(frame.time, contact, sequence, out);
    return true;
  }
  virtual std::string name() const = 0;
};

}  // namespace beatsim::haptic
