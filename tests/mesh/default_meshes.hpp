// tests/mesh/default_meshes.hpp
// The built-in scenes' meshes, made once per test binary (meshing dominates the sanitizer run).
#pragma once

#include "mesh/membrane.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh::test {

inline Scene membrane_scene(int order) {
  Scene s = load_scene("membrane");
  s.mesh.order = order;
  return s;
}

// The default membrane mesh (one tip at the centre), linear or quadratic.
inline const TetMesh& default_membrane(int order) {
  static const TetMesh linear = make_membrane_mesh(membrane_scene(1));
  static const TetMesh quadratic = make_membrane_mesh(membrane_scene(2));
  return order == 2 ? quadratic : linear;
}

}  // namespace beatsim::mesh::test
