// mesh/heart_patch.hpp
// A patch of beating-heart surface: a curved slab under a cap of an ellipsoid.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// The slab over the ellipse (x/A)^2 + (y/B)^2 <= 1 (A = length/2, B = width/2, outline a polygon
// with vertices on the ellipse) between the top surface z = h phi(x, y) and the base
// z = h phi(x, y) - thickness, phi = 1 - (x/A)^2 - (y/B)^2 (thickness measured along z).
// Built by meshing the flat prism z in [-thickness, 0] with TetGen and shearing it by
// z += h phi(x, y), a map of unit Jacobian determinant, so tets keep their orientation; every
// node lies exactly on its surface and quadratic mid-edge nodes sit at straight-edge midpoints.
// Node sets: "tracked" (heart_tracked_points, in that order), "top", "base" (the bottom face,
// fixed) and "side".
TetMesh make_heart_patch_mesh(const Scene& scene);

// The tracked surface points' plane positions (x, y), mm: the grid of pitch
// geometry.tracked_spacing through the centre, inside the ellipse shrunk by half a pitch,
// row-major (y descending, then x ascending) like the membrane's dots.
std::vector<Eigen::Vector2d> heart_tracked_points(const HeartPatchGeometry& geometry);

// Height of the top surface at (x, y), mm: h (1 - (x/A)^2 - (y/B)^2).
double heart_top_height(const HeartPatchGeometry& geometry, double x, double y);

}  // namespace beatsim::mesh
