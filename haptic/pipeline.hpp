// haptic/pipeline.hpp
// The compute of one servo tick, without clock or threads: collision (god-object proxy), force
// rendering from the current contact model, safety. The real-time loop (haptic/servo_loop.hpp)
// and deterministic tests both drive it. No allocation, no lock, no I/O.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "haptic/collision.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/force_renderer.hpp"
#include "haptic/safety.hpp"

namespace beatsim::haptic {

// One tick's record (the per-tick log and the CSV of `beatsim session`).
struct HapticSample {
  double time = 0;                                      // s, session clock at the tick's deadline
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();     // mm
  Eigen::Vector3d proxy = Eigen::Vector3d::Zero();      // mm
  Eigen::Vector3d force = Eigen::Vector3d::Zero();      // N sent to the device
  Eigen::Vector3d requested = Eigen::Vector3d::Zero();  // N from the renderer, before safety
  double depth = 0;                                     // mm behind the surface
  double model_age = 0;                                 // s
  double lateness_us = 0;                               // start minus deadline
  double compute_us = 0;                                // read -> write
  std::uint64_t model_sequence = 0;
  int triangle = -1;
  bool contact = false;
  bool watchdog = false;
};

// What the loop tells the 30 Hz solve about the contact (AH98: the global model sees the user):
// the force the stylus exerts on the tissue, at barycentric weights in a face.
struct ContactFeedback {
  double time = 0;
  bool contact = false;
  int triangle = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_on_tissue = Eigen::Vector3d::Zero();  // N
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();
};

struct PipelineConfig {
  ProxyConfig proxy;
  RenderConfig render;
  SafetyConfig safety;
};

class HapticPipeline {
 public:
  HapticPipeline(const DeviceLimits& limits, PipelineConfig config, double period);
  // Model hand-over, before step(): capture() while the old model is still owned (nullptr: none),
  // then refresh() with the new one.
  void capture(const ContactModel* previous) { renderer_.capture(previous, proxy_.contact()); }
  void refresh(const ContactModel& next, double t) { renderer_.refresh(next, proxy_.contact(), t); }
  // One tick. model may be nullptr (no model yet: zero force).
  HapticSample step(double t, const Eigen::Vector3d& stylus, const ContactModel* model);
  ContactFeedback feedback() const { return feedback_; }
  const SafetyFilter& safety() const { return safety_; }
  const ForceRenderer& renderer() const { return renderer_; }
  const Contact& contact() const { return proxy_.contact(); }

 private:
  GodObject proxy_;
  ForceRenderer renderer_;
  SafetyFilter safety_;
  ContactFeedback feedback_;
};

}  // namespace beatsim::haptic
