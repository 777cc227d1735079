#include "haptic/collision_paper.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "haptic/surface.hpp"

namespace beatsim::haptic {

PaperContact paper_collision(std::span<const Eigen::Vector3d> nodes,
                             std::span<const Eigen::Vector3d> nodal_forces, const Eigen::Vector3d& x,
                             double eps) {
  if (nodes.size() < 3) throw std::invalid_argument("paper collision: needs at least 3 nodes");
  if (!nodal_forces.empty() && nodal_forces.size() != nodes.size())
    throw std::invalid_argument("paper collision: one nodal force per node expected");
  PaperContact r;
  // Steps 1-2: distances, the three smallest.
  std::array<double, 3> d{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity()};
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    const double di = (nodes[i] - x).squaredNorm();
    for (int k = 0; k < 3; ++k) {
      if (di < d[k]) {
        for (int m = 2; m > k; --m) {
          d[m] = d[m - 1];
          r.nodes[m] = r.nodes[m - 1];
        }
        d[k] = di;
        r.nodes[k] = i;
        break;
      }
    }
  }
  // Step 3: sum of the angles between the lines from the stylus to each pair of nodes.
  const Eigen::Vector3d &a = nodes[r.nodes[0]], &b = nodes[r.nodes[1]], &c = nodes[r.nodes[2]];
  const Eigen::Vector3d va = a - x, vb = b - x, vc = c - x;
  auto angle = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return std::atan2(u.cross(v).norm(), u.dot(v));
  };
  const bool on_node = d[0] == 0;
  r.angle_sum = on_node ? 2 * std::numbers::pi : angle(va, vb) + angle(vb, vc) + angle(vc, va);
  r.contact = std::abs(r.angle_sum - 2 * std::numbers::pi) <= eps;
  if (!r.contact) return r;
  // Step 4: interpolate the nodal forces.
  closest_point_on_triangle(x, a, b, c, r.weights);
  if (!nodal_forces.empty())
    for (int k = 0; k < 3; ++k) r.force += r.weights[k] * nodal_forces[r.nodes[k]];
  return r;
}

}  // namespace beatsim::haptic
