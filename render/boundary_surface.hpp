// render/boundary_surface.hpp
// The boundary of a tetrahedral mesh as a triangle surface: the faces that belong to exactly one
// tetrahedron, oriented outwards. This is what the viewer draws and the .vtp files hold.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::render {

struct Surface {
  // #V by 3 vertex positions (mm), world frame.
  Eigen::MatrixX3d vertices;
  // #F by 3 vertex ids (into vertices), counter-clockwise seen from outside.
  Eigen::MatrixX3i triangles;
  // #V mesh node id of each vertex (empty when the surface did not come from a TetMesh).
  std::vector<int> mesh_nodes;
};

// Faces of mesh.tets that no other tetrahedron shares. Quadratic tets contribute their corner
// triangle only (linear display of the boundary). Vertices are the used mesh nodes in increasing
// id order. Throws std::invalid_argument when a tet references a node out of range.
Surface boundary_surface(const mesh::TetMesh& mesh);

// Gathers per-node rows (#N by k, e.g. displacement) onto the surface vertices (#V by k).
Eigen::MatrixXd gather_to_surface(const Surface& surface, const Eigen::MatrixXd& per_node);

}  // namespace beatsim::render
