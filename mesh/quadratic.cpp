// mesh/quadratic.cpp
#include "mesh/quadratic.hpp"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace beatsim::mesh {

TetMesh to_quadratic(const TetMesh& linear) {
  if (linear.order() == 2) return linear;
  static constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  TetMesh q;
  q.node_sets = linear.node_sets;
  q.tets.resize(linear.tet_count(), 10);
  q.tets.leftCols(4) = linear.tets;
  std::unordered_map<std::uint64_t, int> mid_of;
  mid_of.reserve(static_cast<std::size_t>(linear.tet_count()) * 2);
  std::vector<std::pair<int, int>> edges;  // in order of new node ids
  const int n0 = linear.node_count();
  for (int t = 0; t < linear.tet_count(); ++t)
    for (int e = 0; e < 6; ++e) {
      int a = linear.tets(t, kEdges[e][0]), b = linear.tets(t, kEdges[e][1]);
      if (a > b) std::swap(a, b);
      const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
      auto [it, fresh] = mid_of.try_emplace(key, n0 + static_cast<int>(edges.size()));
      if (fresh) edges.emplace_back(a, b);
      q.tets(t, 4 + e) = it->second;
    }
  q.nodes.resize(n0 + static_cast<int>(edges.size()), 3);
  q.nodes.topRows(n0) = linear.nodes;
  for (std::size_t i = 0; i < edges.size(); ++i)
    q.nodes.row(n0 + static_cast<int>(i)) =
        0.5 * (linear.nodes.row(edges[i].first) + linear.nodes.row(edges[i].second));
  return q;
}

}  // namespace beatsim::mesh
