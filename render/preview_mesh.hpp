// render/preview_mesh.hpp
// A structured stand-in tetrahedral mesh of a scene's geometry (membrane disc or heart-patch dome),
// for the viewer's benchmark and tests that need a mesh without TetGen (mesh::make_mesh). Not a
// replacement for it: no dots, rim or indenter node sets, no quality bound.
#pragma once

#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::render {

// nx by ny by nz hexahedral cells, each split into 6 positively oriented tetrahedra (Kuhn split,
// conforming across cells): 6 nx ny nz tets. The square is mapped onto the disc (membrane) or the
// ellipse (heart patch) by the elliptical-grid map; z runs from the bottom to the top face (top at
// z = 0 for the membrane, the dome z = h(1 - (x/A)^2 - (y/B)^2) for the heart patch). Node set
// "top" holds the top-face nodes. Linear tets. Throws std::invalid_argument for counts < 1.
mesh::TetMesh preview_mesh(const mesh::Scene& scene, int nx, int ny, int nz);

}  // namespace beatsim::render
