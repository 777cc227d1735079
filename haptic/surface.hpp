// haptic/surface.hpp
// The reconstructed triangle surface the stylus touches, with the queries collision needs:
// closest point (signed by the face normal) and first crossing of a segment, both through a
// uniform spatial grid over triangle bounding boxes. Topology (triangles, edge neighbours) is
// fixed; positions are replaced after every solve by set_positions() on the producer side.
// Queries allocate nothing.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace beatsim::haptic {

struct Surface {
  std::vector<Eigen::Vector3d> positions;  // #V, world, mm
  // #F corner ids, counter-clockwise seen from the free side: the face normal (b-a)x(c-a) points
  // out of the tissue, towards where the stylus comes from.
  std::vector<Eigen::Vector3i> triangles;
  // neighbors[f][k]: the face across the edge opposite corner k, -1 on the boundary.
  std::vector<Eigen::Vector3i> neighbors;
  std::vector<int> node_ids;  // #V mesh node id of each vertex (fem::LocalModel::nodes refer to these)

  // Grid (rebuilt by set_positions): cell i,j,k holds cell_items[cell_start[c] .. cell_start[c+1]).
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();
  double cell_size = 1;
  Eigen::Vector3i grid_dims = Eigen::Vector3i::Ones();
  std::vector<int> cell_start;
  std::vector<int> cell_items;

  int vertex_count() const { return static_cast<int>(positions.size()); }
  int triangle_count() const { return static_cast<int>(triangles.size()); }
};

// Builds a surface: checks the ids, orients nothing (the caller's winding is kept), finds edge
// neighbours and builds the grid. node_ids empty means vertex i is mesh node i. Throws
// std::invalid_argument for out-of-range ids, degenerate faces or non-manifold edges.
Surface make_surface(std::vector<Eigen::Vector3d> positions, std::vector<Eigen::Vector3i> triangles,
                     std::vector<int> node_ids = {});

// Replaces the vertex positions (same count) and rebuilds the grid. Producer side.
void set_positions(Surface& surface, const std::vector<Eigen::Vector3d>& positions);

struct SurfacePoint {
  int triangle = -1;                               // -1: nothing found
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();  // barycentric weights of point in triangle
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit face normal
  double signed_distance = 0;                         // (x - point) . normal
};

// Closest point of one triangle to x (Ericson, Real-Time Collision Detection, 5.1.5), with its
// barycentric weights.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& x, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          Eigen::Vector3d& bary);

// Unit normal of face f.
Eigen::Vector3d face_normal(const Surface& surface, int f);

// Closest point of the surface to x within max_distance (mm); triangle = -1 when none.
SurfacePoint closest_point(const Surface& surface, const Eigen::Vector3d& x, double max_distance);

// First face the segment a -> b crosses from its front (free) side to its back; triangle = -1
// when none.
SurfacePoint first_crossing(const Surface& surface, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace beatsim::haptic
