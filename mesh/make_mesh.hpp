// mesh/make_mesh.hpp
// The scene's mesh, whatever its kind.
#pragma once

#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// make_membrane_mesh (one tip at the centre) or make_heart_patch_mesh, by scene.kind.
TetMesh make_mesh(const Scene& scene);

}  // namespace beatsim::mesh
