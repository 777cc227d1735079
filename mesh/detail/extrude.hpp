// mesh/detail/extrude.hpp
// Layered slabs: a planar triangulation swept down into prisms, each split into three tets.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh::detail {

// The faces of a linear tet mesh lying in the plane z = z0 (within tol), counter-clockwise seen
// from +z when the mesh lies below the plane.
std::vector<std::array<int, 3>> faces_in_plane(const TetMesh& mesh, double z0, double tol);

struct Extrusion {
  TetMesh mesh;             // linear, positively oriented, no node sets
  std::vector<int> top_of;  // input node id -> output node id on the top layer (-1: not used)
};

// Sweeps the triangles (ids into nodes, all at one z) down by `thickness` in `layers` equal
// layers. Node ids: layer k (0 = top) holds the used input nodes in increasing input id order.
// Each prism is split by the lowest-id rule (the quad diagonal joins the lower-id corner above
// to the higher-id corner below), so neighbouring prisms share diagonals and the mesh conforms.
Extrusion extrude_down(const Eigen::MatrixX3d& nodes, const std::vector<std::array<int, 3>>& triangles,
                       double thickness, int layers);

}  // namespace beatsim::mesh::detail
