#include "haptic/force_renderer.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <stdexcept>

namespace beatsim::haptic {

ForceRenderer::ForceRenderer(const DeviceLimits& limits, RenderConfig config) : config_(config) {
  if (!(config.coupling_stiffness > 0) || !(config.blend_time >= 0))
    throw std::invalid_argument("render: coupling_stiffness must be > 0 and blend_time >= 0");
  k_ = limits.max_stiffness > 0 ? std::min(config.coupling_stiffness, limits.max_stiffness)
                                : config.coupling_stiffness;
}

void ForceRenderer::capture(const ContactModel* previous, const Contact& contact) {
  captured_ = previous && previous->valid && contact.active && contact.triangle >= 0 &&
              contact.triangle < previous->surface.triangle_count();
  if (captured_) before_ = point_law(*previous, contact.triangle, contact.bary);
}

void ForceRenderer::refresh(const ContactModel& next, const Contact& contact, double t) {
  anchor_offset_.setZero();
  refresh_time_ = t;
  if (!captured_ || !next.valid || !contact.active || contact.triangle >= next.surface.triangle_count())
    return;
  const PointLaw after = point_law(next, contact.triangle, contact.bary);
  anchor_offset_ = before_.anchor() - after.anchor();
  captured_ = false;
}

RenderOutput ForceRenderer::render(const ContactModel& model, const Contact& contact,
                                   const Eigen::Vector3d& stylus, double t) const {
  RenderOutput out;
  out.surface_point = stylus;
  if (!model.valid || !contact.active || contact.triangle < 0) return out;
  const PointLaw law = point_law(model, contact.triangle, contact.bary);
  const double remaining =
      config_.blend_time > 0 ? std::clamp(1 - (t - refresh_time_) / config_.blend_time, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d anchor = law.anchor() + remaining * anchor_offset_;
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() + k_ * law.compliance;
  const Eigen::Vector3d F = A.partialPivLu().solve(k_ * (stylus - anchor));
  out.surface_point = anchor + law.compliance * F;
  if (F.dot(contact.normal) >= 0) return out;  // the tissue never pulls the stylus in
  out.device_force = -F;
  out.contact = true;
  return out;
}

}  // namespace beatsim::haptic
