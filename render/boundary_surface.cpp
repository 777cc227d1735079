// render/boundary_surface.cpp
#include "render/boundary_surface.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace beatsim::render {
namespace {

// A positively oriented tet (det[x1-x0, x2-x0, x3-x0] > 0) has these outward faces.
constexpr std::array<std::array<int, 3>, 4> kOutwardFaces{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

std::uint64_t face_key(std::array<int, 3> f) {
  std::sort(f.begin(), f.end());
  return (static_cast<std::uint64_t>(f[0]) << 42) | (static_cast<std::uint64_t>(f[1]) << 21) |
         static_cast<std::uint64_t>(f[2]);
}

}  // namespace

Surface boundary_surface(const mesh::TetMesh& mesh) {
  const int n = mesh.node_count();
  if (mesh.tets.cols() != 4 && mesh.tets.cols() != 10 && mesh.tets.rows() > 0)
    throw std::invalid_argument("boundary_surface: tets must have 4 or 10 columns, got " +
                                std::to_string(mesh.tets.cols()));
  if (n >= (1 << 21)) throw std::invalid_argument("boundary_surface: more than 2^21 nodes");
  // key -> (face, count)
  std::unordered_map<std::uint64_t, std::pair<std::array<int, 3>, int>> faces;
  faces.reserve(static_cast<size_t>(mesh.tet_count()) * 4);
  for (int t = 0; t < mesh.tet_count(); ++t) {
    for (int c = 0; c < 4; ++c)
      if (mesh.tets(t, c) < 0 || mesh.tets(t, c) >= n)
        throw std::invalid_argument("boundary_surface: tet " + std::to_string(t) + " references node " +
                                    std::to_string(mesh.tets(t, c)) + " of " + std::to_string(n));
    for (const auto& lf : kOutwardFaces) {
      const std::array<int, 3> f{mesh.tets(t, lf[0]), mesh.tets(t, lf[1]), mesh.tets(t, lf[2])};
      auto [it, inserted] = faces.try_emplace(face_key(f), f, 0);
      ++it->second.second;
    }
  }
  std::vector<std::array<int, 3>> boundary;
  for (const auto& [key, fc] : faces)
    if (fc.second == 1) boundary.push_back(fc.first);
  // Deterministic order, independent of the hash table.
  std::sort(boundary.begin(), boundary.end());

  std::vector<int> vertex_of(static_cast<size_t>(n), -1);
  for (const auto& f : boundary)
    for (int v : f) vertex_of[static_cast<size_t>(v)] = 0;
  Surface s;
  for (int i = 0; i < n; ++i)
    if (vertex_of[static_cast<size_t>(i)] == 0) {
      vertex_of[static_cast<size_t>(i)] = static_cast<int>(s.mesh_nodes.size());
      s.mesh_nodes.push_back(i);
    }
  s.vertices.resize(static_cast<Eigen::Index>(s.mesh_nodes.size()), 3);
  for (size_t i = 0; i < s.mesh_nodes.size(); ++i)
    s.vertices.row(static_cast<Eigen::Index>(i)) = mesh.nodes.row(s.mesh_nodes[i]);
  s.triangles.resize(static_cast<Eigen::Index>(boundary.size()), 3);
  for (size_t i = 0; i < boundary.size(); ++i)
    for (int k = 0; k < 3; ++k)
      s.triangles(static_cast<Eigen::Index>(i), k) =
          vertex_of[static_cast<size_t>(boundary[i][static_cast<size_t>(k)])];
  return s;
}

Eigen::MatrixXd gather_to_surface(const Surface& surface, const Eigen::MatrixXd& per_node) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(surface.mesh_nodes.size()), per_node.cols());
  for (size_t i = 0; i < surface.mesh_nodes.size(); ++i) {
    const int node = surface.mesh_nodes[i];
    if (node >= per_node.rows())
      throw std::invalid_argument("gather_to_surface: per-node field has " + std::to_string(per_node.rows()) +
                                  " rows, surface needs node " + std::to_string(node));
    out.row(static_cast<Eigen::Index>(i)) = per_node.row(node);
  }
  return out;
}

}  // namespace beatsim::render
