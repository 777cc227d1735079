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
// TetGen triangulates the flat ellipse (tracked points as vertices, edge length
// mesh.edge_length / 2^mesh.refine); that triangulation is lifted onto the dome and lowered
// for the base, and TetGen fills the closed curved boundary with -Y (boundary kept exactly, so
// every surface node lies on its surface) under the radius-edge bound mesh.radius_edge_ratio.
// Quadratic mid-edge nodes sit at straight-edge midpoints (on chords of the dome).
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
