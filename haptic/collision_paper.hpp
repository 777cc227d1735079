// haptic/collision_paper.hpp
// The paper's collision detection (section 4.2), as written: each servo tick, take the three of the
// 47 surface nodes (31 dots, 16 rim) nearest the stylus; the stylus touches the area they enclose
// when the angles subtended at the stylus by the three pairs of nodes sum to 2 pi +- eps; the
// force is interpolated from the nodal forces. The paper gives neither eps nor the interpolation:
// eps is a parameter here, and the weights are the barycentric coordinates of the stylus projected
// on the plane of the three nodes (clamped to the triangle). Kept for comparison with the robust
// default (haptic/collision.hpp); it has no notion of side, so it misses deep contacts and reports
// contacts above the surface (tests/haptic/collision_test.cpp shows both).
#pragma once

#include <Eigen/Core>

#include <array>
#include <span>

namespace beatsim::haptic {

struct PaperContact {
  bool contact = false;
  std::array<int, 3> nodes{-1, -1, -1};  // the three nearest, nearest first
  double angle_sum = 0;                  // rad
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // interpolated nodal force, N (zero without contact)
};

// nodes: the surface nodes (mm); nodal_forces: one per node (N), or empty for geometry only;
// eps: tolerance on the angle sum, rad. No allocation.
PaperContact paper_collision(std::span<const Eigen::Vector3d> nodes,
                             std::span<const Eigen::Vector3d> nodal_forces, const Eigen::Vector3d& stylus,
                             double eps);

}  // namespace beatsim::haptic
