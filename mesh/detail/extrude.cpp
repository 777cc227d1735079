// mesh/detail/extrude.cpp
#include "mesh/detail/extrude.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace beatsim::mesh::detail {

std::vector<std::array<int, 3>> faces_in_plane(const TetMesh& mesh, double z0, double tol) {
  static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // outward
  std::vector<std::array<int, 3>> out;
  for (int t = 0; t < mesh.tet_count(); ++t)
    for (const auto& f : kFaces) {
      const std::array<int, 3> ids{mesh.tets(t, f[0]), mesh.tets(t, f[1]), mesh.tets(t, f[2])};
      if (std::all_of(ids.begin(), ids.end(), [&](int v) { return std::abs(mesh.nodes(v, 2) - z0) <= tol; }))
        out.push_back(ids);
    }
  return out;
}

Extrusion extrude_down(const Eigen::MatrixX3d& nodes, const std::vector<std::array<int, 3>>& triangles,
                       double thickness, int layers) {
  Extrusion x;
  x.top_of.assign(static_cast<std::size_t>(nodes.rows()), -1);
  for (const auto& tri : triangles)
    for (int v : tri) x.top_of[static_cast<std::size_t>(v)] = 0;
  int per_layer = 0;
  for (int& id : x.top_of)
    if (id == 0) id = per_layer++;
  const double z0 = triangles.empty() ? 0.0 : nodes(triangles[0][0], 2);
  x.mesh.nodes.resize(static_cast<Eigen::Index>(per_layer) * (layers + 1), 3);
  for (int v = 0; v < nodes.rows(); ++v) {
    const int local = x.top_of[static_cast<std::size_t>(v)];
    if (local < 0) continue;
    for (int k = 0; k <= layers; ++k)
      x.mesh.nodes.row(k * per_layer + local) << nodes(v, 0), nodes(v, 1), z0 - thickness * k / layers;
  }
  x.mesh.tets.resize(static_cast<Eigen::Index>(triangles.size()) * layers * 3, 4);
  int t = 0;
  for (const auto& tri : triangles) {
    std::array<int, 3> s{x.top_of[static_cast<std::size_t>(tri[0])],
                         x.top_of[static_cast<std::size_t>(tri[1])],
                         x.top_of[static_cast<std::size_t>(tri[2])]};
    std::sort(s.begin(), s.end());
    for (int k = 0; k < layers; ++k) {
      const int up = k * per_layer, dn = (k + 1) * per_layer;
      const std::array<std::array<int, 4>, 3> split{{{up + s[0], up + s[1], up + s[2], dn + s[2]},
                                                     {up + s[0], up + s[1], dn + s[1], dn + s[2]},
                                                     {up + s[0], dn + s[0], dn + s[1], dn + s[2]}}};
      for (auto c : split) {
        const Eigen::Vector3d a = x.mesh.nodes.row(c[0]), b = x.mesh.nodes.row(c[1]),
                              d = x.mesh.nodes.row(c[2]), e = x.mesh.nodes.row(c[3]);
        if ((b - a).cross(d - a).dot(e - a) < 0) std::swap(c[0], c[1]);
        x.mesh.tets.row(t++) << c[0], c[1], c[2], c[3];
      }
    }
  }
  return x;
}

}  // namespace beatsim::mesh::detail
