// haptic/pipeline.hpp
// The compute of one servo tick, without clock or threads: collision, force rendering from the
// current contact model, safety. The real-time loop (haptic/servo_loop.hpp) and deterministic
// tests both drive it. No allocation, no lock, no I/O.
//
// Two run-time switches (haptic/modes.hpp), set from any thread and read once per tick from an
// atomic: the collision test (the robust god object, or the paper's 3-of-47-nodes angle-sum test)
// and the force law (the FEM local model, or the Roark oracle eq. 4.1 through the same virtual
// coupling: F = k_c d / (1 + k_c y/W) along the normal, the series of coupling and plate). Both
// collision tests run every tick, so the god object stays seated while the paper's test is in
// use; after a switch the requested force cross-fades from the old mode's to the new one's over
// switch_ramp_time, and the safety rate limit still holds, so a switch in contact does not kick.
//
// The paper's force (step 4, "interpolated from the force at each node"): at each of the three
// nodes the force the active law gives for the stylus's depth below the plane of the three nodes
// (FEM: the node's compliance in the local model, zero for a node outside the contact set or held
// by vision; Roark: eq. 4.1 at the node), interpolated with the test's barycentric weights.
// In paper mode the contact feedback carries no load: the paper renders from the measured surface.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>

#include "haptic/collision.hpp"
#include "haptic/collision_paper.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/force_renderer.hpp"
#include "haptic/modes.hpp"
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
  CollisionMode collision = CollisionMode::robust;  // what this tick ran
  ForceSource force_source = ForceSource::fem;
  bool switching = false;  // within switch_ramp_time of a mode switch (force cross-fading)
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
  CollisionMode collision = CollisionMode::robust;  // at start
  ForceSource force_source = ForceSource::fem;
  double paper_eps = 0.05;         // rad, the paper's tolerance on the angle sum (it gives none)
  double switch_ramp_time = 0.05;  // s, cross-fade of the force after a mode switch
};

class HapticPipeline {
 public:
  HapticPipeline(const DeviceLimits& limits, PipelineConfig config, double period);
  // Any thread, wait-free; the loop picks the new mode up at its next tick.
  void set_collision(CollisionMode m) { collision_.store(m, std::memory_order_relaxed); }
  void set_force_source(ForceSource f) { force_.store(f, std::memory_order_relaxed); }
  CollisionMode collision() const { return collision_.load(std::memory_order_relaxed); }
  ForceSource force_source() const { return force_.load(std::memory_order_relaxed); }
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
  const PaperContact& paper_contact() const { return paper_; }

 private:
  struct Rendered {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N on the stylus, before safety
    Eigen::Vector3d proxy = Eigen::Vector3d::Zero();
    double depth = 0;
    int triangle = -1;
    bool contact = false;
  };
  Rendered render(CollisionMode c, ForceSource f, const ContactModel& model, const Eigen::Vector3d& stylus,
                  double t) const;
  PipelineConfig config_;
  std::atomic<CollisionMode> collision_;
  std::atomic<ForceSource> force_;
  CollisionMode active_collision_, previous_collision_;
  ForceSource active_force_, previous_force_;
  double switch_time_ = -1e300;
  PaperContact paper_;
  GodObject proxy_;
  ForceRenderer renderer_;
  SafetyFilter safety_;
  ContactFeedback feedback_;
};

}  // namespace beatsim::haptic
