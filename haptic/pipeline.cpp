#include "haptic/pipeline.hpp"

#include <limits>

namespace beatsim::haptic {

HapticPipeline::HapticPipeline(const DeviceLimits& limits, PipelineConfig config, double period)
    : proxy_(config.proxy), renderer_(limits, config.render), safety_(limits, config.safety, period) {}

HapticSample HapticPipeline::step(double t, const Eigen::Vector3d& stylus, const ContactModel* model) {
  HapticSample s;
  s.time = t;
  s.stylus = stylus;
  RenderOutput out;
  double age = std::numeric_limits<double>::infinity();
  if (model && model->valid && stylus.allFinite()) {
    const Contact& c = proxy_.update(model->surface, stylus);
    out = renderer_.render(*model, c, stylus, t);
    age = t - model->time;
    s.model_sequence = model->local.sequence;
    s.proxy = c.proxy;
    s.depth = c.depth;
    s.triangle = c.triangle;
    s.contact = c.active;
    feedback_.triangle = c.triangle;
    feedback_.bary = c.bary;
  } else {
    s.proxy = stylus;
    feedback_.triangle = -1;
  }
  s.requested = out.device_force;
  s.force = safety_.apply(out.device_force, age);
  s.model_age = age;
  s.watchdog = safety_.status().watchdog;
  feedback_.time = t;
  feedback_.contact = s.contact;
  feedback_.force_on_tissue = -s.force;
  feedback_.stylus = stylus;
  return s;
}

}  // namespace beatsim::haptic
