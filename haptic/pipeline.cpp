#include "haptic/pipeline.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace beatsim::haptic {

HapticPipeline::HapticPipeline(const DeviceLimits& limits, PipelineConfig config, double period)
    : config_(config),
      collision_(config.collision),
      force_(config.force_source),
      active_collision_(config.collision),
      previous_collision_(config.collision),
      active_force_(config.force_source),
      previous_force_(config.force_source),
      proxy_(config.proxy),
      renderer_(limits, config.render),
      safety_(limits, config.safety, period) {
  if (!(config.paper_eps > 0) || !(config.switch_ramp_time >= 0))
    throw std::invalid_argument("pipeline: paper_eps must be > 0 and switch_ramp_time >= 0");
}

HapticPipeline::Rendered HapticPipeline::render(CollisionMode cm, ForceSource fs, const ContactModel& m,
                                                const Eigen::Vector3d& x, double t) const {
  Rendered r;
  r.proxy = x;
  const double k = renderer_.coupling_stiffness();
  if (cm == CollisionMode::robust) {
    const Contact& c = proxy_.contact();
    r.triangle = c.triangle;
    if (fs == ForceSource::fem) {
      const RenderOutput out = renderer_.render(m, c, x, t);
      r.force = out.device_force;
      r.contact = c.active;
      r.proxy = c.proxy;
      r.depth = c.depth;
      return r;
    }
    if (!c.active) return r;
    // Coupling k in series with the plate's 1 / (y/W) at the contact point (eq. 4.1).
    r.contact = true;
    r.proxy = c.proxy;
    r.depth = c.depth;
    r.force = c.normal * (k * c.depth / (1 + k * m.roark_compliance));
    return r;
  }
  // The paper's test: contact inside the three nearest nodes, no side of its own.
  const PaperContact& p = paper_;
  if (!p.contact) return r;
  r.contact = true;
  const std::array<int, 3>& n = p.nodes;
  const Eigen::Vector3d &a = m.paper_nodes[static_cast<std::size_t>(n[0])],
                        &b = m.paper_nodes[static_cast<std::size_t>(n[1])],
                        &c = m.paper_nodes[static_cast<std::size_t>(n[2])];
  Eigen::Vector3d normal = (b - a).cross(c - a);
  const Eigen::Vector3d out = m.paper_normals[static_cast<std::size_t>(n[0])] +
                              m.paper_normals[static_cast<std::size_t>(n[1])] +
                              m.paper_normals[static_cast<std::size_t>(n[2])];
  if (normal.dot(out) < 0) normal = -normal;
  const double len = normal.norm();
  if (!(len > 0)) return r;  // collinear nodes: contact reported, no direction to push
  normal /= len;
  r.proxy = p.weights[0] * a + p.weights[1] * b + p.weights[2] * c;
  r.depth = std::max(0.0, (r.proxy - x).dot(normal));
  // Step 4: the force at each node for this depth, interpolated with the test's weights.
  double magnitude = 0;
  for (int i = 0; i < 3; ++i) {
    const auto node = static_cast<std::size_t>(n[static_cast<std::size_t>(i)]);
    double compliance = 0;  // mm/N along the normal
    if (fs == ForceSource::roark) {
      compliance = m.paper_roark_compliance.empty() ? m.roark_compliance : m.paper_roark_compliance[node];
    } else if (m.paper_face[node] >= 0) {
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      w[m.paper_corner[node]] = 1;
      compliance = normal.dot(point_law(m, m.paper_face[node], w).compliance * normal);
    }
    magnitude += p.weights[i] * k * r.depth / (1 + k * std::max(0.0, compliance));
  }
  r.force = magnitude * normal;
  return r;
}

HapticSample HapticPipeline::step(double t, const Eigen::Vector3d& stylus, const ContactModel* model) {
  HapticSample s;
  s.time = t;
  s.stylus = stylus;
  Eigen::Vector3d requested = Eigen::Vector3d::Zero();
  double age = std::numeric_limits<double>::infinity();
  // One atomic read per switch per tick.
  const CollisionMode want_c = collision_.load(std::memory_order_relaxed);
  const ForceSource want_f = force_.load(std::memory_order_relaxed);
  if (model && model->valid && stylus.allFinite()) {
    // A mode the model cannot serve runs as the default (and the sample says so).
    const CollisionMode cm = want_c == CollisionMode::paper && model->paper_nodes.size() >= 3
                                 ? CollisionMode::paper
                                 : CollisionMode::robust;
    const ForceSource fs =
        want_f == ForceSource::roark && model->roark_valid ? ForceSource::roark : ForceSource::fem;
    if (cm != active_collision_ || fs != active_force_) {
      previous_collision_ = active_collision_;
      previous_force_ = active_force_;
      active_collision_ = cm;
      active_force_ = fs;
      switch_time_ = t;
    }
    // Both tests every tick: the god object must see the whole stylus path to stay seated.
    const Contact& c = proxy_.update(model->surface, stylus);
    paper_ = model->paper_nodes.size() >= 3
                 ? paper_collision(model->paper_nodes, {}, stylus, config_.paper_eps)
                 : PaperContact{};
    const Rendered now = render(cm, fs, *model, stylus, t);
    requested = now.force;
    const double since = t - switch_time_;
    if (since < config_.switch_ramp_time) {
      const Rendered before = render(previous_collision_, previous_force_, *model, stylus, t);
      const double a = since / config_.switch_ramp_time;
      requested = (1 - a) * before.force + a * now.force;
      s.switching = true;
    }
    age = t - model->time;
    s.model_sequence = model->local.sequence;
    s.proxy = now.proxy;
    s.depth = now.depth;
    s.triangle = now.triangle;
    s.contact = now.contact;
    s.collision = cm;
    s.force_source = fs;
    // The FEM is loaded where the god object touches, in robust mode only: the paper's algorithm
    // renders from the surface as measured and does not load the model (its held nodes would
    // otherwise push the model away from the stylus each refresh and chatter at the FEM rate).
    feedback_.triangle = c.active && cm == CollisionMode::robust ? c.triangle : -1;
    feedback_.bary = c.bary;
  } else {
    s.proxy = stylus;
    s.collision = active_collision_;
    s.force_source = active_force_;
    feedback_.triangle = -1;
  }
  s.requested = requested;
  s.force = safety_.apply(requested, age);
  s.model_age = age;
  s.watchdog = safety_.status().watchdog;
  feedback_.time = t;
  feedback_.contact = s.contact && feedback_.triangle >= 0;
  feedback_.force_on_tissue = -s.force;
  feedback_.stylus = stylus;
  return s;
}

}  // namespace beatsim::haptic
