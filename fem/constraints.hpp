// fem/constraints.hpp
// Dirichlet boundary conditions as a small value (after Drake's DirichletBoundaryCondition): a map
// from node to its prescribed displacement (all three components). Clamped nodes carry zero.
// The set of constrained nodes fixes the factorisation (fem/model.hpp); the values change per frame.
#pragma once

#include <Eigen/Core>

#include <map>
#include <vector>

namespace beatsim::fem {

class Constraints {
 public:
  // u = 0 at every node of the list.
  Constraints& clamp(const std::vector<int>& nodes);
  // u = value (mm) at node; a later call for the same node replaces the value.
  Constraints& prescribe(int node, const Eigen::Vector3d& value);

  const std::map<int, Eigen::Vector3d>& nodes() const { return nodes_; }
  // Constrained node ids, ascending (the order of FemModel's prescribed-value vector).
  std::vector<int> node_ids() const;
  bool contains(int node) const { return nodes_.count(node) != 0; }
  bool empty() const { return nodes_.empty(); }

  // Throws std::invalid_argument naming the node when an id is outside [0, node_count) or a value
  // is not finite.
  void check(int node_count) const;
  // Writes the prescribed values into a full displacement vector (3 node_count, node-major).
  void apply_to_state(Eigen::VectorXd& u) const;
  // The prescribed values stacked node-major in node_ids() order (3 |nodes|).
  Eigen::VectorXd values() const;

 private:
  std::map<int, Eigen::Vector3d> nodes_;
};

}  // namespace beatsim::fem
