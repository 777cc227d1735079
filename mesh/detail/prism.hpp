// mesh/detail/prism.hpp
// Shared by the membrane and the heart patch: the PLC of a vertical prism over a planar polygon,
// with points and constraint polygons embedded in its top face, and a test for the side wall.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/tetgen_mesher.hpp"

namespace beatsim::mesh::detail {

struct PrismInput {
  std::vector<Eigen::Vector2d> ring;        // outline, counter-clockwise, no repeated point
  double z_top = 0, z_bottom = -1;          // mm
  std::vector<Eigen::Vector2d> top_points;  // points that must be vertices of the top face
  std::vector<std::vector<int>> top_loops;  // closed constraint polygons, ids into top_points
  double ring_size = 1;                     // target edge length at the ring, mm
  std::vector<double> top_point_sizes;      // target edge length at each top point, mm
};

// Point layout of the result: top ring [0, n), bottom ring [n, 2n), top points [2n, 2n + m).
Plc prism_plc(const PrismInput& in);

// Whether the plane point p lies on the polygon's outline (within tol, mm).
bool on_outline(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& p, double tol);

// Whether p lies inside or on the closed polygon (within tol, mm).
bool inside_or_on(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p, double tol);

// Distance from p to the segment [a, b].
double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

}  // namespace beatsim::mesh::detail
