// mesh/quality.hpp
// Element measures used to check and report meshes.
#pragma once

#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// Signed volume of tet i from its four corners, mm^3: det[x1-x0, x2-x0, x3-x0] / 6.
double tet_volume(const TetMesh& mesh, int i);

// Sum of the signed volumes of all tets, mm^3 (straight-sided: corners only).
double total_volume(const TetMesh& mesh);

struct DihedralRange {
  double min_deg = 0;
  double max_deg = 0;
};

// Smallest and largest interior dihedral angle over all tets, degrees (corners only).
DihedralRange dihedral_range(const TetMesh& mesh);

// Largest circumradius / shortest edge over all tets (TetGen's -q measure; 0.612 for the
// regular tet), corners only.
double max_radius_edge_ratio(const TetMesh& mesh);

}  // namespace beatsim::mesh
