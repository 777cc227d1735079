// apps/session/stages.hpp
// The model and vision stages of a session for a scene, wired once for `beatsim session` and the
// live viewer: the membrane with the dot tracker on the twin's beating membrane or on recorded
// frames, the heart patch with the SSD tracker on the twin's beating heart (both driving the FEM
// by their tracked nodes), or scripted motion (no tracking) with the FEM or a synthetic stand-in.
#pragma once

#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>

#include "apps/session/fem_stage.hpp"
#include "apps/session/frame_source.hpp"
#include "apps/session/model_stage.hpp"
#include "apps/session/session.hpp"
#include "apps/session/synthetic_stage.hpp"
#include "apps/session/vision_stage.hpp"
#include "fem/roark.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "vision/rig.hpp"

namespace beatsim::session {

// The runtime settings both `session` and `view` take from the scene: the camera, FEM and haptic
// rates, the servo's real-time request and spin, and the renderer's blend over one FEM period.
inline SessionConfig session_config(const mesh::Scene& scene, double duration, bool realtime,
                                    double spin_us) {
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

struct SessionStageOptions {
  std::string vision = "twin";  // twin | recorded | scripted
  std::string model = "fem";    // fem | synthetic (scripted only)
  int contact_nodes = 6;
  std::string left, right, stereo_video, rig;  // recorded frames; rig: default the scene's
  int twin_frames = 25;                        // frames per beat of the twin's loop
  double beat_amplitude = 1.5;                 // mm, membrane bulge of the twin
  int supersample = 2;                         // twin anti-aliasing
};

struct SessionStages {
  std::unique_ptr<ModelStage> model;
  std::unique_ptr<FrameSource> frames;  // null: scripted motion (the stamped stand-in)
};

// Throws std::invalid_argument naming the option for a bad combination. Progress (rendering,
// meshing) goes to progress when not null.
inline SessionStages make_session_stages(const mesh::Scene& scene, const SessionStageOptions& args,
                                         std::ostream* progress) {
  const bool heart = scene.kind == mesh::SceneKind::heart_patch;
  if (heart && args.vision != "twin")
    throw std::invalid_argument("--vision '" + args.vision +
                                "': the heart patch runs on the twin's beating heart (--vision twin) only");
  auto say = [&](const std::string& text) {
    if (progress) *progress << text << "\n";
  };
  const fem::Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius,
                         scene.membrane.thickness};
  SessionStages out;
  std::unique_ptr<ModelStage>& stage = out.model;
  std::unique_ptr<FrameSource>& frames = out.frames;
  if (heart) {
    if (args.model != "fem")
      throw std::invalid_argument("--model '" + args.model + "': the heart patch is fem only");
    const std::string rig_file = args.rig.empty() ? scene.rig.string() : args.rig;
    if (rig_file.empty()) throw std::invalid_argument("--rig: no rig file given and the scene names none");
    const vision::StereoRig rig = vision::read_rig(rig_file);
    say("session: meshing the heart patch...");
    const mesh::TetMesh tets = mesh::make_mesh(scene);
    const std::vector<int>& tracked = tets.set("tracked");
    std::vector<Eigen::Vector2d> uv;
    for (int n : tracked) uv.emplace_back(tets.nodes(n, 0), tets.nodes(n, 1));
    std::vector<Eigen::Vector2d> seeds;
    StereoLoop loop = render_beating_heart(scene, rig, args.twin_frames, scene.rates.camera, args.supersample,
                                           uv, seeds, progress);
    say(std::string("session: precomputing the vision-driven FEM (superposition over ") +
        std::to_string(tracked.size()) + " tracked nodes)...");
    frames = std::make_unique<SsdTrackedFrames>(rig, std::move(seeds), std::move(loop));
    auto fem = std::make_unique<FemVisionStage>(
        tets, scene.material, tets.set("base"), tracked, args.contact_nodes,
        "heart patch, base held, " + std::to_string(tracked.size()) + " tracked surface points");
    fem->set_roark(roark_plate_of(scene));
    stage = std::move(fem);
  } else if (args.vision == "twin" || args.vision == "recorded") {
    if (args.model != "fem")
      throw std::invalid_argument("--model '" + args.model +
                                  "': vision drives the fem model only (use --vision "
                                  "scripted for the synthetic stand-in)");
    const std::string rig_file = args.rig.empty() ? scene.rig.string() : args.rig;
    if (rig_file.empty()) throw std::invalid_argument("--rig: no rig file given and the scene names none");
    const vision::StereoRig rig = vision::read_rig(rig_file);
    StereoLoop loop = args.vision == "twin"
                          ? render_beating_membrane(scene, rig, args.twin_frames, scene.rates.camera,
                                                    args.beat_amplitude, args.supersample, progress)
                          : read_recorded_frames(args.left, args.right, args.stereo_video, rig, progress);
    say("session: meshing the membrane and precomputing the vision-driven FEM (superposition)...");
    const mesh::TetMesh tets = mesh::make_mesh(scene);
    const std::vector<int>& dots = tets.set("dots");
    if (dots.size() != scene.membrane.dots.size())
      throw std::runtime_error("the mesh's dots set does not match the scene's dot layout");
    frames = std::make_unique<DotTrackedFrames>(rig, scene.membrane.dots, std::move(loop));
    auto fem =
        std::make_unique<FemVisionStage>(tets, scene.material, tets.set("clamp"), dots, args.contact_nodes,
                                         "membrane, clamp held, " + std::to_string(dots.size()) + " dots");
    fem->set_roark(roark_plate_of(scene));
    stage = std::move(fem);
  } else if (args.vision != "scripted") {
    throw std::invalid_argument("--vision '" + args.vision + "': expected twin, recorded or scripted");
  } else if (args.model == "fem") {
    say("session: meshing and factorising the membrane...");
    auto fem = std::make_unique<FemMembraneStage>(scene, haptic::beating_rim(scene.membrane.radius),
                                                  args.contact_nodes);
    fem->set_roark(roark_plate_of(scene));
    stage = std::move(fem);
  } else if (args.model == "synthetic") {
    stage = std::make_unique<SyntheticStage>(
        haptic::SyntheticMembraneConfig{.radius = scene.membrane.radius,
                                        .centre_stiffness = fem::roark_force_from_deflection(1.0, 0.0, plate),
                                        .contact_nodes = std::max(3, args.contact_nodes)},
        haptic::beating_rim(scene.membrane.radius));
  } else {
    throw std::invalid_argument("--model '" + args.model + "': expected fem or synthetic");
  }
  return out;
}

}  // namespace beatsim::session
