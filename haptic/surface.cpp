#include "haptic/surface.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace beatsim::haptic {
namespace {

Eigen::Vector3i cell_of(const Surface& s, const Eigen::Vector3d& x) {
  Eigen::Vector3i c;
  for (int k = 0; k < 3; ++k) {
    const double v = std::floor((x[k] - s.grid_origin[k]) / s.cell_size);
    c[k] = static_cast<int>(std::clamp(v, 0.0, static_cast<double>(s.grid_dims[k] - 1)));
  }
  return c;
}

int cell_index(const Surface& s, int i, int j, int k) {
  return (k * s.grid_dims[1] + j) * s.grid_dims[0] + i;
}

void build_grid(Surface& s) {
  Eigen::AlignedBox3d box;
  for (const auto& p : s.positions) box.extend(p);
  double edge_sum = 0;
  for (const auto& t : s.triangles) edge_sum += (s.positions[t[0]] - s.positions[t[1]]).norm();
  const double mean_edge = s.triangles.empty() ? 1.0 : edge_sum / static_cast<double>(s.triangles.size());
  double cell = std::max(mean_edge, 1e-6);
  const Eigen::Vector3d extent = box.sizes().cwiseMax(1e-9);
  // At most 64 cells along an axis keeps the grid small for big, coarse surfaces.
  cell = std::max(cell, extent.maxCoeff() / 64.0);
  s.cell_size = cell;
  s.grid_origin = box.min();
  for (int k = 0; k < 3; ++k) s.grid_dims[k] = std::max(1, static_cast<int>(std::ceil(extent[k] / cell)));
  const int cells = s.grid_dims.prod();
  s.cell_start.assign(static_cast<std::size_t>(cells) + 1, 0);
  auto for_cells = [&](int f, auto&& fn) {
    Eigen::AlignedBox3d tb;
    for (int k = 0; k < 3; ++k) tb.extend(s.positions[s.triangles[f][k]]);
    const Eigen::Vector3i lo = cell_of(s, tb.min()), hi = cell_of(s, tb.max());
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) fn(cell_index(s, i, j, k));
  };
  for (int f = 0; f < s.triangle_count(); ++f) for_cells(f, [&](int c) { ++s.cell_start[c + 1]; });
  for (int c = 0; c < cells; ++c) s.cell_start[c + 1] += s.cell_start[c];
  s.cell_items.resize(static_cast<std::size_t>(s.cell_start[cells]));
  std::vector<int> fill(s.cell_start.begin(), s.cell_start.end() - 1);
  for (int f = 0; f < s.triangle_count(); ++f) for_cells(f, [&](int c) { s.cell_items[fill[c]++] = f; });
}

}  // namespace

Surface make_surface(std::vector<Eigen::Vector3d> positions, std::vector<Eigen::Vector3i> triangles,
                     std::vector<int> node_ids) {
  Surface s;
  const int n = static_cast<int>(positions.size());
  if (n < 3 || triangles.empty()) throw std::invalid_argument("surface: needs at least one triangle");
  for (const auto& p : positions)
    if (!p.allFinite()) throw std::invalid_argument("surface: non-finite vertex position");
  if (!node_ids.empty() && static_cast<int>(node_ids.size()) != n)
    throw std::invalid_argument("surface: node_ids has " + std::to_string(node_ids.size()) + " entries for " +
                                std::to_string(n) + " vertices");
  std::map<std::pair<int, int>, std::pair<int, int>> edges;  // sorted edge -> (face, corner opposite)
  s.neighbors.assign(triangles.size(), Eigen::Vector3i::Constant(-1));
  for (int f = 0; f < static_cast<int>(triangles.size()); ++f) {
    const Eigen::Vector3i& t = triangles[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= n)
        throw std::invalid_argument("surface: triangle " + std::to_string(f) + " has vertex id " +
                                    std::to_string(t[k]) + " outside [0, " + std::to_string(n) + ")");
    if ((positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]).norm() < 1e-12)
      throw std::invalid_argument("surface: triangle " + std::to_string(f) + " is degenerate");
    for (int k = 0; k < 3; ++k) {
      const int a = t[(k + 1) % 3], b = t[(k + 2) % 3];
      const auto key = std::minmax(a, b);
      const auto it = edges.find(key);
      if (it == edges.end()) {
        edges.emplace(key, std::make_pair(f, k));
      } else {
        const auto [g, kg] = it->second;
        if (g < 0 || s.neighbors[g][kg] != -1)
          throw std::invalid_argument("surface: edge " + std::to_string(a) + "-" + std::to_string(b) +
                                      " is shared by more than two triangles");
        s.neighbors[g][kg] = f;
        s.neighbors[f][k] = g;
      }
    }
  }
  if (node_ids.empty()) {
    node_ids.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) node_ids[i] = i;
  }
  s.positions = std::move(positions);
  s.triangles = std::move(triangles);
  s.node_ids = std::move(node_ids);
  build_grid(s);
  return s;
}

void set_positions(Surface& surface, const std::vector<Eigen::Vector3d>& positions) {
  if (positions.size() != surface.positions.size())
    throw std::invalid_argument("surface: set_positions with " + std::to_string(positions.size()) +
                                " positions for " + std::to_string(surface.positions.size()) + " vertices");
  surface.positions = positions;
  build_grid(surface);
}

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          Eigen::Vector3d& bary) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = {1, 0, 0};
    return a;
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    bary = {0, 1, 0};
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    bary = {1 - v, v, 0};
    return a + v * ab;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    bary = {0, 0, 1};
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    bary = {1 - w, 0, w};
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = {0, 1 - w, w};
    return b + w * (c - b);
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  bary = {1 - v - w, v, w};
  return a + v * ab + w * ac;
}

Eigen::Vector3d face_normal(const Surface& s, int f) {
  const Eigen::Vector3i& t = s.triangles[f];
  return (s.positions[t[1]] - s.positions[t[0]]).cross(s.positions[t[2]] - s.positions[t[0]]).normalized();
}

SurfacePoint closest_point(const Surface& s, const Eigen::Vector3d& x, double max_distance) {
  SurfacePoint best;
  double best_d2 = max_distance * max_distance;
  const Eigen::Vector3i c0 = cell_of(s, x);
  const int r_max = s.grid_dims.maxCoeff();
  for (int r = 0; r <= r_max; ++r) {
    const double bound = (r - 1) * s.cell_size;  // nearest possible point of shell r
    if (bound > 0 && bound * bound > best_d2) break;
    for (int k = c0[2] - r; k <= c0[2] + r; ++k) {
      if (k < 0 || k >= s.grid_dims[2]) continue;
      for (int j = c0[1] - r; j <= c0[1] + r; ++j) {
        if (j < 0 || j >= s.grid_dims[1]) continue;
        for (int i = c0[0] - r; i <= c0[0] + r; ++i) {
          if (i < 0 || i >= s.grid_dims[0]) continue;
          if (std::max({std::abs(i - c0[0]), std::abs(j - c0[1]), std::abs(k - c0[2])}) != r) continue;
          const int c = cell_index(s, i, j, k);
          for (int q = s.cell_start[c]; q < s.cell_start[c + 1]; ++q) {
            const int f = s.cell_items[q];
            const Eigen::Vector3i& t = s.triangles[f];
            Eigen::Vector3d bary;
            const Eigen::Vector3d p =
                closest_point_on_triangle(x, s.positions[t[0]], s.positions[t[1]], s.positions[t[2]], bary);
            const double d2 = (x - p).squaredNorm();
            if (d2 < best_d2 || (best.triangle < 0 && d2 <= best_d2)) {
              best_d2 = d2;
              best.triangle = f;
              best.bary = bary;
              best.point = p;
            }
          }
        }
      }
    }
  }
  if (best.triangle >= 0) {
    best.normal = face_normal(s, best.triangle);
    best.signed_distance = (x - best.point).dot(best.normal);
  }
  return best;
}

SurfacePoint first_crossing(const Surface& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  SurfacePoint hit;
  const Eigen::Vector3d dir = b - a;
  if (dir.squaredNorm() == 0) return hit;
  const Eigen::Vector3i lo = cell_of(s, a.cwiseMin(b)), hi = cell_of(s, a.cwiseMax(b));
  double best_t = std::numeric_limits<double>::infinity();
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const int c = cell_index(s, i, j, k);
        for (int q = s.cell_start[c]; q < s.cell_start[c + 1]; ++q) {
          const int f = s.cell_items[q];
          const Eigen::Vector3i& t = s.triangles[f];
          const Eigen::Vector3d& p0 = s.positions[t[0]];
          const Eigen::Vector3d e1 = s.positions[t[1]] - p0, e2 = s.positions[t[2]] - p0;
          const Eigen::Vector3d n = e1.cross(e2);
          if (dir.dot(n) >= 0) continue;  // moving out of the back, or parallel
          // Moller-Trumbore ray/triangle intersection, restricted to the segment.
          const Eigen::Vector3d pv = dir.cross(e2);
          const double det = e1.dot(pv);
          const Eigen::Vector3d tv = a - p0;
          const double u = tv.dot(pv) / det;
          if (u < 0 || u > 1) continue;
          const Eigen::Vector3d qv = tv.cross(e1);
          const double v = dir.dot(qv) / det;
          if (v < 0 || u + v > 1) continue;
          const double tt = e2.dot(qv) / det;
          if (tt < 0 || tt > 1 || tt >= best_t) continue;
          best_t = tt;
          hit.triangle = f;
          hit.bary = {1 - u - v, u, v};
          hit.point = a + tt * dir;
          hit.normal = n.normalized();
          hit.signed_distance = (b - hit.point).dot(hit.normal);
        }
      }
  return hit;
}

}  // namespace beatsim::haptic
