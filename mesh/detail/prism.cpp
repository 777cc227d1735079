// mesh/detail/prism.cpp
#include "mesh/detail/prism.hpp"

#include <algorithm>
#include <cmath>

namespace beatsim::mesh::detail {

Plc prism_plc(const PrismInput& in) {
  const int n = static_cast<int>(in.ring.size());
  const int m = static_cast<int>(in.top_points.size());
  Plc plc;
  plc.points.resize(2 * n + m, 3);
  plc.point_sizes.resize(2 * n + m);
  for (int i = 0; i < n; ++i) {
    plc.points.row(i) << in.ring[static_cast<std::size_t>(i)].x(), in.ring[static_cast<std::size_t>(i)].y(),
        in.z_top;
    plc.points.row(n + i) << in.ring[static_cast<std::size_t>(i)].x(),
        in.ring[static_cast<std::size_t>(i)].y(), in.z_bottom;
    plc.point_sizes(i) = plc.point_sizes(n + i) = in.ring_size;
  }
  for (int j = 0; j < m; ++j) {
    plc.points.row(2 * n + j) << in.top_points[static_cast<std::size_t>(j)].x(),
        in.top_points[static_cast<std::size_t>(j)].y(), in.z_top;
    plc.point_sizes(2 * n + j) = in.top_point_sizes[static_cast<std::size_t>(j)];
  }
  std::vector<std::vector<int>> top, bottom;
  top.emplace_back();
  bottom.emplace_back();
  for (int i = 0; i < n; ++i) {
    top[0].push_back(i);
    bottom[0].push_back(n + i);
  }
  std::vector<bool> in_loop(static_cast<std::size_t>(m), false);
  for (const auto& loop : in.top_loops) {
    std::vector<int> ids;
    for (int id : loop) {
      ids.push_back(2 * n + id);
      in_loop[static_cast<std::size_t>(id)] = true;
    }
    top.push_back(ids);
  }
  // A one-vertex polygon is a point TetGen must keep on the facet.
  for (int j = 0; j < m; ++j)
    if (!in_loop[static_cast<std::size_t>(j)]) top.push_back({2 * n + j});
  plc.facets.push_back(top);
  plc.facets.push_back(bottom);
  for (int i = 0; i < n; ++i) {
    const int k = (i + 1) % n;
    plc.facets.push_back({{i, k, n + k, n + i}});
  }
  return plc;
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

bool on_outline(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& p, double tol) {
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i)
    if (segment_distance(p, ring[i], ring[(i + 1) % n]) <= tol) return true;
  return false;
}

bool inside_or_on(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p, double tol) {
  if (on_outline(poly, p, tol)) return true;
  bool inside = false;  // crossing-number test
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

}  // namespace beatsim::mesh::detail
