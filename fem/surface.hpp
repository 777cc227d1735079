// fem/surface.hpp
// Loads on and samples of the top face: the uniform pressure of a tip patch as consistent nodal
// forces, the displacement at an arbitrary point, and the top-face nodes near a point.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::fem {

// Consistent nodal forces (3N, N) of a uniform pressure on the faces of the top face (boundary
// faces whose corners are all in the node set `face_set`) whose centroid lies within `radius` of
// `centre` (x, y), scaled to a total force `total` (N) along `direction` (unit). For a 3-node
// face each corner takes a third of the face's share; for a 6-node face the corners take none
// and the mid-edge nodes a third each (the consistent load of the quadratic triangle).
// Also returns the patch area (mm^2). Throws std::invalid_argument when the patch holds no face.
Eigen::VectorXd pressure_patch_load(const mesh::TetMesh& mesh, const std::vector<int>& face_set,
                                    const Eigen::Vector2d& centre, double radius, double total,
                                    const Eigen::Vector3d& direction, double* area = nullptr);

// Displacement (mm) at the point x (world, mm) interpolated with the element shape functions of
// the tet containing it (corner barycentrics; straight-sided elements). Throws
// std::invalid_argument when x is outside the mesh by more than a small tolerance.
Eigen::Vector3d displacement_at(const mesh::TetMesh& mesh, const Eigen::VectorXd& u,
                                const Eigen::Vector3d& x);

// Node ids of `set` whose position lies within `radius` of centre (x, y) in the plane.
std::vector<int> nodes_within(const mesh::TetMesh& mesh, const std::vector<int>& set,
                              const Eigen::Vector2d& centre, double radius);

}  // namespace beatsim::fem
