// mesh/tetgen_mesher.hpp
// Tetrahedralises a piecewise linear complex (PLC) with TetGen 1.5 (Si 2015, ACM TOMS 41(2)),
// through its in-memory API. TetGen's headers stay inside tetgen_mesher.cpp (its REAL macro
// breaks other libraries), so this header speaks Eigen and TetMesh only.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// The closed boundary to fill. points: #P by 3 (mm). Each facet is planar and is a list of
// polygons (vertex ids into points): the first is the facet's outline, further ones are
// constraints inside it; a polygon of one vertex is a point that must become a mesh vertex on the
// facet, one of two vertices a segment that must become mesh edges.
struct Plc {
  Eigen::MatrixX3d points;
  std::vector<std::vector<std::vector<int>>> facets;
  // Optional target edge length at each point (mm), interpolated by TetGen (-m). Empty: none.
  Eigen::VectorXd point_sizes;
};

struct TetgenOptions {
  double radius_edge_ratio = 1.5;  // -q bound on circumradius / shortest edge
  double min_dihedral_deg = 0;     // -q second value; 0 keeps TetGen's default
  double max_volume = 0;           // -a bound, mm^3; 0: none
  bool preserve_boundary = false;  // -Y: no Steiner points on the boundary facets
  int order = 1;                   // 2: -o2, 10-node tets in VTK_QUADRATIC_TETRA order
};

// Fills the PLC. Every input point is an output node with its input index and exact
// coordinates (the first #P rows of nodes). The result is positively oriented (tet_mesh.hpp);
// node_sets are left empty. Throws std::invalid_argument for a bad PLC (self-intersecting,
// not closed, options out of range) with TetGen's reason.
TetMesh tetrahedralize_plc(const Plc& plc, const TetgenOptions& options);

}  // namespace beatsim::mesh
