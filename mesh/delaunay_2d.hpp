// mesh/delaunay_2d.hpp
// Delaunay triangulation of a small planar point set.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace beatsim::mesh {

// Triangles (#F by 3, ids into points, counter-clockwise) of the Delaunay triangulation of the
// points' convex hull. Ties between co-circular points (a grid has many) are broken by a fixed
// tiny perturbation (simulation of simplicity in spirit: Edelsbrunner & Muecke 1990), so the
// answer is a valid triangulation and deterministic. Brute force, O(n^4): meant for tens of points
// (the paper's 47-node surface). Throws std::invalid_argument for fewer than 3 points, duplicates
// or all points collinear.
Eigen::MatrixX3i delaunay_2d(const std::vector<Eigen::Vector2d>& points);

}  // namespace beatsim::mesh
