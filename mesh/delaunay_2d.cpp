// mesh/delaunay_2d.cpp
#include "mesh/delaunay_2d.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace beatsim::mesh {
namespace {

double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// > 0 when d lies strictly inside the circle through the counter-clockwise a, b, c.
double incircle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                const Eigen::Vector2d& d) {
  const Eigen::Vector2d p = a - d, q = b - d, r = c - d;
  return p.squaredNorm() * (q.x() * r.y() - q.y() * r.x()) -
         q.squaredNorm() * (p.x() * r.y() - p.y() * r.x()) +
         r.squaredNorm() * (p.x() * q.y() - p.y() * q.x());
}

}  // namespace

Eigen::MatrixX3i delaunay_2d(const std::vector<Eigen::Vector2d>& input) {
  const int n = static_cast<int>(input.size());
  if (n < 3) throw std::invalid_argument("delaunay_2d: needs at least 3 points, got " + std::to_string(n));
  double scale = 0;
  for (const auto& p : input) {
    if (!p.allFinite()) throw std::invalid_argument("delaunay_2d: non-finite point");
    scale = std::max(scale, p.cwiseAbs().maxCoeff());
  }
  scale = std::max(scale, 1e-300);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if ((input[static_cast<std::size_t>(i)] - input[static_cast<std::size_t>(j)]).norm() < 1e-9 * scale)
        throw std::invalid_argument("delaunay_2d: points " + std::to_string(i) + " and " + std::to_string(j) +
                                    " coincide");
  // Perturb by a fixed pseudo-random amount far below any meaningful size (1e-7 of the extent),
  // so that no four points are co-circular and no three collinear ones form a triangle.
  std::vector<Eigen::Vector2d> p(input);
  unsigned state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;  // Numerical Recipes LCG
    return static_cast<double>(state >> 8) / static_cast<double>(1u << 24) - 0.5;
  };
  for (auto& q : p) q += 1e-7 * scale * Eigen::Vector2d(next(), next());

  std::vector<Eigen::Vector3i> tris;
  const double area_eps = 1e-10 * scale * scale;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        // Collinear in the input: skip (the perturbed sliver would have no area).
        if (std::abs(orient(input[static_cast<std::size_t>(i)], input[static_cast<std::size_t>(j)],
                            input[static_cast<std::size_t>(k)])) < area_eps)
          continue;
        const double o = orient(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(j)],
                                p[static_cast<std::size_t>(k)]);
        Eigen::Vector3i t = o > 0 ? Eigen::Vector3i(i, j, k) : Eigen::Vector3i(i, k, j);
        bool empty = true;
        for (int m = 0; m < n && empty; ++m)
          if (m != i && m != j && m != k &&
              incircle(p[static_cast<std::size_t>(t[0])], p[static_cast<std::size_t>(t[1])],
                       p[static_cast<std::size_t>(t[2])], p[static_cast<std::size_t>(m)]) > 0)
            empty = false;
        if (empty) tris.push_back(t);
      }
  if (tris.empty()) throw std::invalid_argument("delaunay_2d: all points are collinear");
  Eigen::MatrixX3i out(static_cast<int>(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f) out.row(static_cast<int>(f)) = tris[f].transpose();
  return out;
}

}  // namespace beatsim::mesh
