// apps/session/stages.hpp
// The model and vision stages of a session for a scene, wired once for `beatsim session` and the
// live viewer: the membrane with the dot tracker on the twin's beating membrane or on recorded
// frames, the heart patch with the SSD tracker on the twin's beating heart (both driving the FEM
// by their tracked nodes), or scripted motion (no tracking) with the FEM or a synthetic stand-in.
// The modes are enums, parsed once from the command line (parse_vision, parse_model).
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>

#include "apps/session/fem_stage.hpp"
#include "apps/session/frame_source.hpp"
#include "apps/session/model_stage.hpp"
#include "apps/session/session.hpp"
#include "mesh/scene.hpp"

namespace beatsim::session {

enum class VisionKind {
  twin,      // the digital twin's beating tissue, pre-rendered, tracked at the camera rate
  recorded,  // recorded stereo frames (the membrane's dot tracker), looped
  scripted,  // no tracking: the clamp moves by a scripted beat
};
enum class ModelKind {
  fem,        // the scene's tet mesh and FemModel
  synthetic,  // the cotangent-membrane stand-in (scripted motion only)
};
// option: the option being parsed, for the message. Throw std::invalid_argument.
VisionKind parse_vision(std::string_view text, std::string_view option = "--vision");
ModelKind parse_model(std::string_view text, std::string_view option = "--model");
const char* to_string(VisionKind kind);
const char* to_string(ModelKind kind);

// The runtime settings both `session` and `view` take from the scene: the camera, FEM and haptic
// rates, the servo's real-time request and spin, and the renderer's blend over one FEM period.
SessionConfig session_config(const mesh::Scene& scene, double duration, bool realtime, double spin_us);

struct SessionStageOptions {
  VisionKind vision = VisionKind::twin;
  ModelKind model = ModelKind::fem;
  int contact_nodes = 6;
  std::string left, right, stereo_video, rig;  // recorded frames; rig: default the scene's
  int twin_frames = 25;                        // frames per beat of the twin's loop
  double beat_amplitude = 1.5;                 // mm, membrane bulge of the twin
  int supersample = 2;                         // twin anti-aliasing
};

// Checks the combination of the scene and the modes before anything is meshed or rendered.
// Throws std::invalid_argument naming the option.
void check_stage_options(const mesh::Scene& scene, const SessionStageOptions& options);

struct SessionStages {
  std::unique_ptr<ModelStage> model;
  FemStage* fem = nullptr;              // model when it is a FEM stage (null: the synthetic stand-in)
  std::unique_ptr<FrameSource> frames;  // null: scripted motion (the stamped stand-in)
};

// Throws std::invalid_argument naming the option for a bad combination. Progress (rendering,
// meshing) goes to progress when not null.
SessionStages make_session_stages(const mesh::Scene& scene, const SessionStageOptions& options,
                                  std::ostream* progress);

}  // namespace beatsim::session
