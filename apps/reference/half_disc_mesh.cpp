// apps/reference/half_disc_mesh.cpp
#include "apps/reference/half_disc_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace beatsim::reference {
namespace {

// Distance from p_local = (r0, 0) to the rim circle of radius a along the direction theta.
double ray_to_rim(double r0, double a, double theta) {
  const double s = std::sin(theta);
  return -r0 * std::cos(theta) + std::sqrt(a * a - r0 * r0 * s * s);
}

// Geometric grading of n elements over a length L, the first of size h: the ratio g with
// h (g^n - 1) / (g - 1) = L (g < 1 when n h > L), by bisection on log g.
double growth(double L, double h, int n) {
  auto length = [&](double g) {
    return std::abs(g - 1) < 1e-12 ? n * h : h * (std::pow(g, n) - 1) / (g - 1);
  };
  if (std::abs(n * h - L) <= 1e-12 * L) return 1.0;
  double lo = -10, hi = 10;  // log g
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (length(std::exp(mid)) < L ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

// Position (0..L) after u elements of a geometric grading that starts with size h and ratio g.
double geometric(double u, double h, double g) {
  return g == 1.0 ? u * h : h * (std::pow(g, u) - 1) / (g - 1);
}

}  // namespace

double HalfDiscMesh::rho(double u, double theta) const {
  if (u <= core) return tip_radius - geometric(core - u, edge, growth(tip_radius, edge, core));
  const double L = ray_to_rim(r0, radius, theta) - tip_radius;
  return tip_radius + geometric(u - core, edge, growth(L, edge, radial));
}

Eigen::Vector2d HalfDiscMesh::grid_coordinates(const Eigen::Vector2d& local_xy) const {
  const Eigen::Vector2d d(local_xy.x() - r0, std::max(0.0, local_xy.y()));
  const double r = d.norm();
  const double theta = r > 0 ? std::atan2(d.y(), d.x()) : 0.0;
  // Inverse of geometric(): the number of elements that reach x.
  auto count = [&](double x, double L, int n) {
    const double g = growth(L, edge, n);
    return g == 1.0 ? x / edge : std::log1p(x * (g - 1) / edge) / std::log(g);
  };
  const double u = r <= tip_radius ? core - count(tip_radius - r, tip_radius, core)
                                   : core + count(std::min(r, ray_to_rim(r0, radius, theta)) - tip_radius,
                                                  ray_to_rim(r0, radius, theta) - tip_radius, radial);
  return {2.0 * angular * theta / std::numbers::pi,
          2.0 * std::clamp(u, 0.0, static_cast<double>(core + radial))};
}

namespace {

int& grid_at(HalfDiscMesh& m, int i, int j, int k) {
  return m.grid[static_cast<std::size_t>((k * m.nj + j) * m.ni + i)];
}

// The map's parameters and the empty grid of half-indices.
HalfDiscMesh map_parameters(const ReferenceProblem& problem, const MeshSize& size) {
  HalfDiscMesh m;
  m.r0 = problem.load_point.norm();
  m.phi = m.r0 > 0 ? std::atan2(problem.load_point.y(), problem.load_point.x()) : 0.0;
  m.radius = problem.membrane.radius;
  m.tip_radius = problem.tip_radius;
  m.edge = size.edge;
  m.core = size.core;
  m.radial = size.radial;
  m.angular = size.angular;
  m.ni = 2 * size.angular + 1;
  m.nj = 2 * (size.core + size.radial) + 1;
  m.nk = 2 * size.layers + 1;
  m.grid.assign(static_cast<std::size_t>(m.ni * m.nj * m.nk), -1);
  return m;
}

// Nodes at the grid's half-indices on the star-shaped map about p; fills the grid's ids.
void place_nodes(HalfDiscMesh& m, const MeshSize& size, double t) {
  // Layers thinner towards the top face, where the bonded tip's edge concentrates the strain.
  const double layer_g = growth(t, t * size.top_layer, size.layers);
  std::vector<Eigen::Vector3d> xyz;
  for (int k = 0; k < m.nk; ++k) {
    const double z = -geometric(size.layers - 0.5 * k, t * size.top_layer, layer_g);
    for (int j = 0; j < m.nj; ++j) {
      for (int i = 0; i < m.ni; ++i) {
        const int odd = (i % 2) + (j % 2) + (k % 2);
        if (j == 0) {  // the axis through p: one node per height, shared by every angle
          grid_at(m, i, j, k) = i == 0 ? static_cast<int>(xyz.size()) : grid_at(m, 0, 0, k);
          if (i == 0) xyz.emplace_back(m.r0, 0.0, z);
          continue;
        }
        if (odd > 1) continue;  // serendipity elements have no face or body centre nodes
        const double theta = std::numbers::pi * i / (m.ni - 1);
        const double rho = m.rho(0.5 * j, theta);
        grid_at(m, i, j, k) = static_cast<int>(xyz.size());
        xyz.emplace_back(m.r0 + rho * std::cos(theta), rho * std::sin(theta), z);
      }
    }
  }
  m.nodes.resize(static_cast<Eigen::Index>(xyz.size()), 3);
  for (std::size_t n = 0; n < xyz.size(); ++n) m.nodes.row(static_cast<Eigen::Index>(n)) = xyz[n].transpose();
}

// The 15-node wedge of the innermost ring at angle index I, layer index K, collapsed onto p.
std::array<int, 15> wedge_at(const HalfDiscMesh& m, int I, int K) {
  return {m.at(0, 0, K),     m.at(I, 2, K),         m.at(I + 2, 2, K),     m.at(0, 0, K + 2),
          m.at(I, 2, K + 2), m.at(I + 2, 2, K + 2), m.at(I, 1, K),         m.at(I + 1, 2, K),
          m.at(I + 2, 1, K), m.at(I, 1, K + 2),     m.at(I + 1, 2, K + 2), m.at(I + 2, 1, K + 2),
          m.at(0, 0, K + 1), m.at(I, 2, K + 1),     m.at(I + 2, 2, K + 1)};
}

// The 20-node hexahedron whose lowest corner is at half-indices (I, J, K).
std::array<int, 20> hex_at(const HalfDiscMesh& m, int I, int J, int K) {
  std::array<int, 20> h{};
  const int ci[4] = {I, I, I + 2, I + 2}, cj[4] = {J, J + 2, J + 2, J};
  for (int c = 0; c < 4; ++c) {
    h[static_cast<std::size_t>(c)] = m.at(ci[c], cj[c], K);
    h[static_cast<std::size_t>(c + 4)] = m.at(ci[c], cj[c], K + 2);
    const int d = (c + 1) % 4;  // mid-edge of corners c and d
    h[static_cast<std::size_t>(c + 8)] = m.at((ci[c] + ci[d]) / 2, (cj[c] + cj[d]) / 2, K);
    h[static_cast<std::size_t>(c + 12)] = m.at((ci[c] + ci[d]) / 2, (cj[c] + cj[d]) / 2, K + 2);
    h[static_cast<std::size_t>(c + 16)] = m.at(ci[c], cj[c], K + 1);
  }
  return h;
}

// Elements: edge 1-2 along rho, 1-4 along theta, 1-5 along z, so (rho, theta, z) is
// right-handed and the Jacobian positive.
void connect_elements(HalfDiscMesh& m, const MeshSize& size) {
  for (int kl = 0; kl < size.layers; ++kl) {
    const int K = 2 * kl;
    for (int ia = 0; ia < size.angular; ++ia) {
      const int I = 2 * ia;
      for (int jr = 0; jr < size.core + size.radial; ++jr) {
        const int J = 2 * jr;
        const bool top_layer = kl == size.layers - 1, in_footprint = jr < size.core;
        if (jr == 0) {
          if (top_layer) m.footprint_wedges.push_back(static_cast<int>(m.wedges.size()));
          m.wedges.push_back(wedge_at(m, I, K));
          continue;
        }
        if (top_layer && in_footprint) m.footprint_hexes.push_back(static_cast<int>(m.hexes.size()));
        m.hexes.push_back(hex_at(m, I, J, K));
      }
    }
  }
}

// Node sets, each id once, ascending.
void collect_node_sets(HalfDiscMesh& m, const MeshSize& size) {
  const int top_k = m.nk - 1, rim_j = m.nj - 1, edge_j = 2 * size.core;
  auto add = [](std::vector<int>& set, int id) {
    if (id >= 0) set.push_back(id);
  };
  for (int k = 0; k < m.nk; ++k)
    for (int j = 0; j < m.nj; ++j)
      for (int i = 0; i < m.ni; ++i) {
        const int id = m.at(i, j, k);
        if (id < 0 || (j == 0 && i > 0)) continue;
        if (j == rim_j) add(m.rim, id);
        if (j == 0 || i == 0 || i == m.ni - 1) add(m.symmetry, id);
        if (k == top_k) add(m.top, id);
        if (k == top_k && j <= edge_j) add(m.footprint, id);
      }
  for (auto* set : {&m.rim, &m.symmetry, &m.top, &m.footprint}) {
    std::sort(set->begin(), set->end());
    set->erase(std::unique(set->begin(), set->end()), set->end());
  }
  m.load_node = m.at(0, 0, top_k);
}

}  // namespace

HalfDiscMesh half_disc_mesh(const ReferenceProblem& problem) {
  validate(problem);
  const MeshSize size = mesh_size(problem.mesh_level);
  HalfDiscMesh m = map_parameters(problem, size);
  place_nodes(m, size, problem.membrane.thickness);
  connect_elements(m, size);
  collect_node_sets(m, size);
  return m;
}

}  // namespace beatsim::reference
