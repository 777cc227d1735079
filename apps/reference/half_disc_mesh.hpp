// apps/reference/half_disc_mesh.hpp
// The reference's own structured mesh of half the clamped disc. Any load point p has a mirror
// symmetry plane through the disc centre and p, so the model works in a local frame where p lies
// on the +x axis at (|p|, 0) and keeps the half y >= 0 with uy = 0 on y = 0.
//
// The disc is star-shaped about p: node (I, J, K) of a grid of half-element indices sits on the
// ray from p at angle theta = pi I / (2 angular), at a distance rho from p graded geometrically
// away from the footprint's edge (rho = tip radius, where the bonded tip concentrates the strain)
// inwards to p and outwards to the rim, and at a height graded the same way towards the top face. The
// innermost ring collapses onto p (15-node wedges), the rest are 20-node hexahedra (quadratic serendipity),
// mid-side nodes on the curved map.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "apps/reference/problem.hpp"

namespace beatsim::reference {

struct HalfDiscMesh {
  Eigen::MatrixX3d nodes;                          // #N by 3, mm, local frame; node id = row (deck id + 1)
  std::vector<std::array<int, 20>> hexes;          // CalculiX C3D20 order
  std::vector<std::array<int, 15>> wedges;         // CalculiX C3D15 order
  std::vector<int> rim, symmetry, footprint, top;  // node sets (footprint: top nodes rho <= tip)
  int load_node = -1;                              // the top node at p
  std::vector<int> footprint_hexes, footprint_wedges;  // top-layer elements of the footprint
  // Local -> world: rotate by phi about z; p_local = (r0, 0).
  double r0 = 0, phi = 0;
  // Grid bookkeeping for interpolation: node id at half-index (I, J, K), -1 where none.
  int ni = 0, nj = 0, nk = 0;  // 2 angular + 1, 2 (core + radial) + 1, 2 layers + 1
  std::vector<int> grid;
  int at(int i, int j, int k) const { return grid[static_cast<std::size_t>((k * nj + j) * ni + i)]; }
  // Continuous half-indices (I, J) of a local top-face point with y >= 0 (inverse of the map).
  Eigen::Vector2d grid_coordinates(const Eigen::Vector2d& local_xy) const;

  // Distance from p of radial half-index position u (in elements) along the ray at theta.
  double rho(double u, double theta) const;
  // Map parameters.
  double radius = 0, tip_radius = 0, edge = 0;
  int core = 0, radial = 0, angular = 0;
};

// Builds the mesh of the problem's membrane, load point, tip radius and mesh level.
HalfDiscMesh half_disc_mesh(const ReferenceProblem& problem);

}  // namespace beatsim::reference
