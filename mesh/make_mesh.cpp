// mesh/make_mesh.cpp
#include "mesh/make_mesh.hpp"

#include "mesh/heart_patch.hpp"
#include "mesh/membrane.hpp"

namespace beatsim::mesh {

TetMesh make_mesh(const Scene& scene) {
  switch (scene.kind) {
    case SceneKind::membrane:
      return make_membrane_mesh(scene);
    case SceneKind::heart_patch:
      return make_heart_patch_mesh(scene);
  }
  throw SceneError(scene.source.string() + ": kind: unknown scene kind");
}

}  // namespace beatsim::mesh
