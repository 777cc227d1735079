#include "apps/session/stages.hpp"

#include <algorithm>
#include <ostream>
#include <stdexcept>

#include "apps/session/synthetic_stage.hpp"
#include "apps/session/vision_stage.hpp"
#include "fem/roark.hpp"
#include "mesh/make_mesh.hpp"
#include "vision/rig.hpp"

namespace beatsim::session {

VisionKind parse_vision(std::string_view text, std::string_view option) {
  if (text == "twin") return VisionKind::twin;
  if (text == "recorded") return VisionKind::recorded;
  if (text == "scripted") return VisionKind::scripted;
  throw std::invalid_argument(std::string(option) + " '" + std::string(text) +
                              "': expected twin, recorded or scripted");
}

ModelKind parse_model(std::string_view text, std::string_view option) {
  if (text == "fem") return ModelKind::fem;
  if (text == "synthetic") return ModelKind::synthetic;
  throw std::invalid_argument(std::string(option) + " '" + std::string(text) +
                              "': expected fem or synthetic");
}

const char* to_string(VisionKind kind) {
  return kind == VisionKind::twin ? "twin" : kind == VisionKind::recorded ? "recorded" : "scripted";
}
const char* to_string(ModelKind kind) { return kind == ModelKind::fem ? "fem" : "synthetic"; }

SessionConfig session_config(const mesh::Scene& scene, double duration, bool realtime, double spin_us) {
  SessionConfig cfg;
  cfg.duration = duration;
  cfg.camera_rate = scene.rates.camera;
  cfg.fem_rate = scene.rates.fem;
  cfg.servo.rate = scene.rates.haptic;
  cfg.servo.realtime = realtime;
  cfg.servo.spin_time = spin_us * 1e-6;
  cfg.servo.log_capacity = 1 << 15;
  cfg.pipeline.render.blend_time = 1 / scene.rates.fem;
  return cfg;
}

void check_stage_options(const mesh::Scene& scene, const SessionStageOptions& o) {
  if (scene.kind == mesh::SceneKind::heart_patch) {
    if (o.vision != VisionKind::twin)
      throw std::invalid_argument(std::string("--vision '") + to_string(o.vision) +
                                  "': the heart patch runs on the twin's beating heart (--vision twin) only");
    if (o.model != ModelKind::fem)
      throw std::invalid_argument(std::string("--model '") + to_string(o.model) +
                                  "': the heart patch is fem only");
  } else if (o.vision != VisionKind::scripted && o.model != ModelKind::fem) {
    throw std::invalid_argument(
        std::string("--model '") + to_string(o.model) +
        "': vision drives the fem model only (use --vision scripted for the synthetic "
        "stand-in)");
  }
}

namespace {

vision::StereoRig rig_of(const mesh::Scene& scene, const SessionStageOptions& o) {
  const std::string rig_file = o.rig.empty() ? scene.rig.string() : o.rig;
  if (rig_file.empty()) throw std::invalid_argument("--rig: no rig file given and the scene names none");
  return vision::read_rig(rig_file);
}

void say(std::ostream* progress, const std::string& text) {
  if (progress) *progress << text << "\n";
}

// The heart patch: the SSD tracker on the twin's beating heart drives the FEM, base held.
void heart_stages(const mesh::Scene& scene, const SessionStageOptions& o, std::ostream* progress,
                  SessionStages& out) {
  const vision::StereoRig rig = rig_of(scene, o);
  say(progress, "session: meshing the heart patch...");
  const mesh::TetMesh tets = mesh::make_mesh(scene);
  const std::vector<int>& tracked = tets.set("tracked");
  std::vector<Eigen::Vector2d> uv;
  for (int n : tracked) uv.emplace_back(tets.nodes(n, 0), tets.nodes(n, 1));
  std::vector<Eigen::Vector2d> seeds;
  StereoLoop loop =
      render_beating_heart(scene, rig, o.twin_frames, scene.rates.camera, o.supersample, uv, seeds, progress);
  say(progress, std::string("session: precomputing the vision-driven FEM (superposition over ") +
                    std::to_string(tracked.size()) + " tracked nodes)...");
  out.frames = std::make_unique<SsdTrackedFrames>(rig, std::move(seeds), std::move(loop));
  auto fem = std::make_unique<FemVisionStage>(
      tets, scene.material, tets.set("base"), tracked, o.contact_nodes,
      "heart patch, base held, " + std::to_string(tracked.size()) + " tracked surface points");
  fem->set_roark(roark_plate_of(scene));
  out.fem = fem.get();
  out.model = std::move(fem);
}

// The membrane seen by the dot tracker (the twin's beating membrane or recorded frames), clamp held.
void tracked_membrane_stages(const mesh::Scene& scene, const SessionStageOptions& o, std::ostream* progress,
                             SessionStages& out) {
  const vision::StereoRig rig = rig_of(scene, o);
  StereoLoop loop = o.vision == VisionKind::twin
                        ? render_beating_membrane(scene, rig, o.twin_frames, scene.rates.camera,
                                                  o.beat_amplitude, o.supersample, progress)
                        : read_recorded_frames(o.left, o.right, o.stereo_video, rig, progress);
  say(progress, "session: meshing the membrane and precomputing the vision-driven FEM (superposition)...");
  const mesh::TetMesh tets = mesh::make_mesh(scene);
  const std::vector<int>& dots = tets.set("dots");
  if (dots.size() != scene.membrane.dots.size())
    throw std::runtime_error("the mesh's dots set does not match the scene's dot layout");
  out.frames = std::make_unique<DotTrackedFrames>(rig, scene.membrane.dots, std::move(loop));
  auto fem =
      std::make_unique<FemVisionStage>(tets, scene.material, tets.set("clamp"), dots, o.contact_nodes,
                                       "membrane, clamp held, " + std::to_string(dots.size()) + " dots");
  fem->set_roark(roark_plate_of(scene));
  out.fem = fem.get();
  out.model = std::move(fem);
}

// Scripted motion: the FEM's clamp (or the synthetic stand-in's rim) moved by the scripted beat.
void scripted_stages(const mesh::Scene& scene, const SessionStageOptions& o, std::ostream* progress,
                     SessionStages& out) {
  if (o.model == ModelKind::fem) {
    say(progress, "session: meshing and factorising the membrane...");
    auto fem = std::make_unique<FemMembraneStage>(scene, haptic::beating_rim(scene.membrane.radius),
                                                  o.contact_nodes);
    fem->set_roark(roark_plate_of(scene));
    out.fem = fem.get();
    out.model = std::move(fem);
    return;
  }
  const fem::Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius,
                         scene.membrane.thickness};
  out.model = std::make_unique<SyntheticStage>(
      haptic::SyntheticMembraneConfig{.radius = scene.membrane.radius,
                                      .centre_stiffness = fem::roark_force_from_deflection(1.0, 0.0, plate),
                                      .contact_nodes = std::max(3, o.contact_nodes)},
      haptic::beating_rim(scene.membrane.radius));
}

}  // namespace

SessionStages make_session_stages(const mesh::Scene& scene, const SessionStageOptions& o,
                                  std::ostream* progress) {
  check_stage_options(scene, o);
  SessionStages out;
  if (scene.kind == mesh::SceneKind::heart_patch)
    heart_stages(scene, o, progress, out);
  else if (o.vision == VisionKind::scripted)
    scripted_stages(scene, o, progress, out);
  else
    tracked_membrane_stages(scene, o, progress, out);
  return out;
}

}  // namespace beatsim::session
