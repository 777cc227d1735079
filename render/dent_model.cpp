// render/dent_model.cpp
#include "render/dent_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_set>

namespace beatsim::render {

DentModel::DentModel(const Surface& surface, std::vector<int> top, double width_mm)
    : surface_(surface), top_(std::move(top)), width_(width_mm) {
  if (top_.empty()) throw std::invalid_argument("dent model: no top-surface vertices");
  if (!(width_mm > 0) || !std::isfinite(width_mm))
    throw std::invalid_argument("dent model: width must be > 0 mm");
  for (int v : top_)
    if (v < 0 || v >= surface_.vertices.rows())
      throw std::invalid_argument("dent model: vertex " + std::to_string(v) + " is not on the surface");
}

std::vector<int> DentModel::vertices_of(const Surface& surface, const std::vector<int>& set_nodes) {
  const std::unordered_set<int> nodes(set_nodes.begin(), set_nodes.end());
  std::vector<int> out;
  for (size_t i = 0; i < surface.mesh_nodes.size(); ++i)
    if (nodes.count(surface.mesh_nodes[i])) out.push_back(static_cast<int>(i));
  return out;
}

Dent DentModel::probe(const Eigen::Vector3d& stylus) const {
  Dent d;
  double best = std::numeric_limits<double>::infinity();
  int nearest = top_.front();
  for (int v : top_) {
    const double dx = surface_.vertices(v, 0) - stylus.x(), dy = surface_.vertices(v, 1) - stylus.y();
    const double r2 = dx * dx + dy * dy;
    if (r2 < best) best = r2, nearest = v;
  }
  d.contact = surface_.vertices.row(nearest).transpose();
  d.depth_mm = std::max(0.0, d.contact.z() - stylus.z());
  d.contact_flag = d.depth_mm > 0;
  return d;
}

Dent DentModel::apply(const Eigen::Vector3d& stylus, Eigen::MatrixX3d& positions,
                      Eigen::VectorXd& magnitude) const {
  const Dent d = probe(stylus);
  const Eigen::Index n = surface_.vertices.rows();
  if (positions.rows() != n) positions.resize(n, 3);
  if (magnitude.size() != n) magnitude.resize(n);
  positions = surface_.vertices;
  magnitude.setZero();
  if (!d.contact_flag) return d;
  const double inv = 1 / (2 * width_ * width_);
  // Every vertex moves (the bottom too: a thin membrane dents through), by the in-plane distance.
  for (Eigen::Index v = 0; v < n; ++v) {
    const double dx = surface_.vertices(v, 0) - d.contact.x(), dy = surface_.vertices(v, 1) - d.contact.y();
    const double u = d.depth_mm * std::exp(-(dx * dx + dy * dy) * inv);  // = depth_at(vertex v, d)
    positions(v, 2) -= u;
    magnitude(v) = u;
  }
  return d;
}

double DentModel::depth_at(const Eigen::Vector3d& x, const Dent& d) const {
  if (!d.contact_flag) return 0;
  const double dx = x.x() - d.contact.x(), dy = x.y() - d.contact.y();
  return d.depth_mm * std::exp(-(dx * dx + dy * dy) / (2 * width_ * width_));
}

Eigen::Vector3d scripted_stylus(double t, double period_s, double rest_top_z, double max_depth_mm) {
  const double phase = std::fmod(std::max(0.0, t), period_s) / period_s;  // 0..1
  // Height: 10 mm above the surface at phase 0 and 1, max_depth below it at phase 0.5.
  const double press = std::sin(M_PI * phase);
  const double z = rest_top_z + 10 - (10 + max_depth_mm) * press;
  const double angle = 2 * M_PI * 2 * phase;  // two turns per press
  const double r = 8 * press;
  return {r * std::cos(angle), r * std::sin(angle), z};
}

}  // namespace beatsim::render
