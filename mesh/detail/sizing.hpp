// mesh/detail/sizing.hpp
// Mesh size from the scene's mesh settings.
#pragma once

#include <cmath>
#include <string>

#include "mesh/scene.hpp"

namespace beatsim::mesh::detail {

// mesh.edge_length halved mesh.refine times, mm; throws SceneError for a bad size.
inline double target_edge(const Scene& s) {
  const std::string file = s.source.empty() ? std::string("scene") : s.source.string();
  if (!(s.mesh.edge_length > 0) || !std::isfinite(s.mesh.edge_length))
    throw SceneError(file + ": mesh.edge_length must be a positive number of mm");
  if (s.mesh.refine < 0 || s.mesh.refine > 8)
    throw SceneError(file + ": mesh.refine must be in [0, 8] (each level halves edge_length)");
  if (s.mesh.order != 1 && s.mesh.order != 2) throw SceneError(file + ": mesh.order must be 1 or 2");
  return std::ldexp(s.mesh.edge_length, -s.mesh.refine);
}

// Volume of the regular tetrahedron of edge h: h^3 / (6 sqrt 2), used as TetGen's -a bound.
inline double regular_tet_volume(double h) { return h * h * h / (6.0 * std::sqrt(2.0)); }

}  // namespace beatsim::mesh::detail
