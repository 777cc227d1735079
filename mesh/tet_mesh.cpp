// mesh/tet_mesh.cpp
#include "mesh/tet_mesh.hpp"

#include <stdexcept>

namespace beatsim::mesh {

const std::vector<int>& TetMesh::set(const std::string& name) const {
  const auto it = node_sets.find(name);
  if (it == node_sets.end()) {
    std::string known;
    for (const auto& [key, ids] : node_sets) known += (known.empty() ? "" : ", ") + key;
    throw std::out_of_range("TetMesh: no node set \"" + name + "\" (has: " + known + ")");
  }
  return it->second;
}

}  // namespace beatsim::mesh
