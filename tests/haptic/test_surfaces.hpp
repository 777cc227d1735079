// tests/haptic/test_surfaces.hpp
// Small surfaces and models built for the haptic tests, independent of the code under test.
#pragma once

#include <cmath>
#include <vector>

#include "haptic/contact_model.hpp"
#include "haptic/surface.hpp"

namespace beatsim::haptic::test {

// A regular grid of (nx+1) x (ny+1) vertices with pitch h in z = height(x, y), split into
// counter-clockwise triangles (normal +z for a flat grid), centred on the origin.
template <typename Height>
Surface grid_surface(int nx, int ny, double h, Height height) {
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> F;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = (i - nx / 2.0) * h, y = (j - ny / 2.0) * h;
      P.emplace_back(x, y, height(x, y));
    }
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      F.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      F.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return make_surface(P, F);
}

inline Surface plane(int n = 10, double h = 5.0) {
  return grid_surface(n, n, h, [](double, double) { return 0.0; });
}

// A contact model on a surface: every vertex in c (up to 12 nearest the origin), stiffness k on
// each node's diagonal plus a coupling to its neighbours in c, at rest (u0 = 0, f0 = 0).
inline ContactModel plane_model(const Surface& s, double k_node = 0.5, double coupling = 0.1) {
  ContactModel m;
  m.surface = s;
  std::vector<int> order(s.positions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return s.positions[a].squaredNorm() < s.positions[b].squaredNorm(); });
  const int n = std::min<int>(fem::LocalModel::kMaxNodes, static_cast<int>(order.size()));
  m.local.count = n;
  for (int i = 0; i < n; ++i) {
    m.local.nodes[i] = s.node_ids[order[i]];
    m.local.rest[i] = s.positions[order[i]];
  }
  // Diagonally dominant symmetric, so SPD.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = (m.local.rest[i] - m.local.rest[j]).norm();
      const double v = i == j ? k_node : (d < 8 ? -coupling / (n - 1) : 0.0);
      m.local.stiffness.block<3, 3>(3 * i, 3 * j) = v * Eigen::Matrix3d::Identity();
    }
  m.local.sequence = 1;
  return m;
}

}  // namespace beatsim::haptic::test
