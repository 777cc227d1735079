// mesh/quadratic.hpp
// Second-order (10-node) tetrahedra from linear ones.
#pragma once

#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// Adds one node at the midpoint of every edge (shared by the tets around it) and returns the
// #T by 10 mesh in VTK_QUADRATIC_TETRA order (tet_mesh.hpp). The corner nodes keep their ids
// (new nodes come after them), so node sets stay valid; they are copied unchanged (mid-edge
// nodes are not added to them). A quadratic mesh is returned as it is.
TetMesh to_quadratic(const TetMesh& linear);

}  // namespace beatsim::mesh
