#include "fem/constraints.hpp"

#include <stdexcept>
#include <string>

namespace beatsim::fem {

Constraints& Constraints::clamp(const std::vector<int>& nodes) {
  for (int n : nodes) nodes_[n] = Eigen::Vector3d::Zero();
  return *this;
}

Constraints& Constraints::prescribe(int node, const Eigen::Vector3d& value) {
  nodes_[node] = value;
  return *this;
}

std::vector<int> Constraints::node_ids() const {
  std::vector<int> ids;
  ids.reserve(nodes_.size());
  for (const auto& [n, v] : nodes_) ids.push_back(n);
  return ids;
}

void Constraints::check(int node_count) const {
  for (const auto& [n, v] : nodes_) {
    if (n < 0 || n >= node_count)
      throw std::invalid_argument("constraints: node " + std::to_string(n) + " outside the mesh [0, " +
                                  std::to_string(node_count) + ")");
    if (!v.allFinite())
      throw std::invalid_argument("constraints: non-finite prescribed displacement at node " +
                                  std::to_string(n));
  }
}

void Constraints::apply_to_state(Eigen::VectorXd& u) const {
  for (const auto& [n, v] : nodes_) u.segment<3>(3 * n) = v;
}

Eigen::VectorXd Constraints::values() const {
  Eigen::VectorXd v(3 * static_cast<Eigen::Index>(nodes_.size()));
  Eigen::Index k = 0;
  for (const auto& [n, value] : nodes_) v.segment<3>(3 * k++) = value;
  return v;
}

}  // namespace beatsim::fem
