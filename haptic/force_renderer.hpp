// haptic/force_renderer.hpp
// Force at the stylus from the contact's point law, through a virtual coupling (Colgate, Stanley &
// Brown 1995; Adams & Hannaford 1999): a spring k_c between the stylus x and the surface point,
// in series with the tissue. The point sits at a + C F (a: the law's anchor, C: its compliance,
// F: the force the stylus exerts on the tissue) and the coupling carries F = k_c (x - a - C F), so
//   F = (I + k_c C)^-1 k_c (x - a);
// the device gets -F, and never a pull (n . F > 0 releases). The series stiffness never exceeds
// k_c, and k_c never exceeds the device's stable stiffness at 1 kHz, which keeps the sampled loop
// passive (b > K T / 2 with the device's own damping b).
//
// Multirate ([AH98]): a new solve may move the anchor (the boundary moved, the model changed). At
// the refresh the renderer takes the offset (old minus new) at the contact and lets it decay
// linearly over one refresh period, so the force follows the 30 Hz model without 30 Hz steps.
// No allocation.
#pragma once

#include <Eigen/Core>

#include "haptic/collision.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/device.hpp"

namespace beatsim::haptic {

struct RenderConfig {
  double coupling_stiffness = 3.0;  // N/mm, clamped to the device's max_stiffness
  double blend_time = 1.0 / 30;     // s, how long a refresh's step in the anchor is spread over
};

struct RenderOutput {
  Eigen::Vector3d device_force = Eigen::Vector3d::Zero();   // N, on the stylus
  Eigen::Vector3d surface_point = Eigen::Vector3d::Zero();  // the loaded surface point a + C F, mm
  bool contact = false;
};

class ForceRenderer {
 public:
  ForceRenderer(const DeviceLimits& limits, RenderConfig config);
  double coupling_stiffness() const { return k_; }
  // A new model is about to replace `previous` (nullptr: none yet): remember the old contact law.
  // Must be called while `previous` is still owned (before LatestValue::take()).
  void capture(const ContactModel* previous, const Contact& contact);
  // `next` replaces it at time t: the steps in p and f0 at the contact start to decay.
  void refresh(const ContactModel& next, const Contact& contact, double t);
  RenderOutput render(const ContactModel& model, const Contact& contact, const Eigen::Vector3d& stylus,
                      double t) const;

 private:
  double k_;
  RenderConfig config_;
  double refresh_time_ = -1e300;
  bool captured_ = false;
  PointLaw before_;
  Eigen::Vector3d anchor_offset_ = Eigen::Vector3d::Zero();
};

}  // namespace beatsim::haptic
