// fem/stiffness.hpp
// Assembles the linear-elastic stiffness of a tetrahedral mesh.
#pragma once

#include <Eigen/SparseCore>

#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::fem {

// nodes: #N by 3 (mm); tets: #T by 4 or #T by 10 (node ids); material in MPa.
// Returns the #3N by #3N symmetric positive semi-definite stiffness (N/mm), both triangles stored,
// dofs node-major (x0 y0 z0 x1 ...). Throws ElementError (fem/element.hpp) naming the first
// degenerate or inverted element, std::invalid_argument for node ids out of range or a bad material.
Eigen::SparseMatrix<double> assemble_stiffness(const mesh::TetMesh& mesh, const mesh::Material& material);

// Checks the mesh itself: finite node positions, 4 or 10 columns, node ids in range.
void check_mesh(const mesh::TetMesh& mesh);

}  // namespace beatsim::fem
