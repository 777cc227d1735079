// tests/fem/test_meshes.hpp
// Small structured tetrahedral meshes for the element and solver tests, independent of the TetGen
// mesher: a box split into tets, a clamped disc made of rings of prisms, and their quadratic
// (10-node) versions with mid-edge nodes on straight edges.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::fem::test {

// Positive orientation: swap two corners of a negatively oriented tet.
inline void orient(const Eigen::MatrixX3d& P, std::array<int, 4>& t) {
  const Eigen::Vector3d a = P.row(t[0]), b = P.row(t[1]), c = P.row(t[2]), d = P.row(t[3]);
  if ((b - a).cross(c - a).dot(d - a) < 0) std::swap(t[1], t[2]);
}

// Splits a prism (bottom a,b,c, top a',b',c' = +off) into three tets with diagonals chosen by the
// global vertex order, so neighbouring prisms agree on their shared quad faces.
inline void split_prism(std::array<int, 3> tri, int off, const Eigen::MatrixX3d& P,
                        std::vector<std::array<int, 4>>& out) {
  std::sort(tri.begin(), tri.end());
  const int a = tri[0], b = tri[1], c = tri[2];
  std::array<std::array<int, 4>, 3> t = {
      {{a, b, c, c + off}, {a, b, c + off, b + off}, {a, a + off, b + off, c + off}}};
  for (auto& x : t) {
    orient(P, x);
    out.push_back(x);
  }
}

inline mesh::TetMesh finish(const Eigen::MatrixX3d& P, const std::vector<std::array<int, 4>>& tets) {
  mesh::TetMesh m;
  m.nodes = P;
  m.tets.resize(static_cast<Eigen::Index>(tets.size()), 4);
  for (std::size_t e = 0; e < tets.size(); ++e)
    for (int k = 0; k < 4; ++k)
      m.tets(static_cast<Eigen::Index>(e), k) = tets[e][static_cast<std::size_t>(k)];
  return m;
}

// Box [0,lx] x [0,ly] x [0,lz] with nx x ny x nz cells, each cell two prisms = six tets.
// Node sets: "xmin", "xmax", "zmin", "zmax".
inline mesh::TetMesh box_mesh(int nx, int ny, int nz, double lx = 1, double ly = 1, double lz = 1) {
  const int sx = nx + 1, sy = ny + 1, layer = sx * sy;
  Eigen::MatrixX3d P(layer * (nz + 1), 3);
  auto id = [&](int i, int j, int k) { return k * layer + j * sx + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) P.row(id(i, j, k)) << lx * i / nx, ly * j / ny, lz * k / nz;
  std::vector<std::array<int, 4>> tets;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        split_prism({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k)}, layer, P, tets);
        split_prism({id(i, j, k), id(i + 1, j + 1, k), id(i, j + 1, k)}, layer, P, tets);
      }
  mesh::TetMesh m = finish(P, tets);
  for (int n = 0; n < m.node_count(); ++n) {
    if (P(n, 0) < 1e-12) m.node_sets["xmin"].push_back(n);
    if (P(n, 0) > lx - 1e-12) m.node_sets["xmax"].push_back(n);
    if (P(n, 2) < 1e-12) m.node_sets["zmin"].push_back(n);
    if (P(n, 2) > lz - 1e-12) m.node_sets["zmax"].push_back(n);
  }
  return m;
}

// Adds mid-edge nodes (at edge midpoints) in VTK_QUADRATIC_TETRA order; node sets are extended by
// the mid-edge nodes whose two ends are both in the set.
inline mesh::TetMesh make_quadratic(const mesh::TetMesh& lin) {
  static constexpr std::array<std::array<int, 2>, 6> kEdges = {
      {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}};
  std::map<std::pair<int, int>, int> mid;
  std::vector<Eigen::Vector3d> extra;
  mesh::TetMesh q;
  q.tets.resize(lin.tet_count(), 10);
  std::vector<std::pair<int, int>> ends;
  for (int e = 0; e < lin.tet_count(); ++e) {
    for (int k = 0; k < 4; ++k) q.tets(e, k) = lin.tets(e, k);
    for (int k = 0; k < 6; ++k) {
      int a = lin.tets(e, kEdges[static_cast<std::size_t>(k)][0]),
          b = lin.tets(e, kEdges[static_cast<std::size_t>(k)][1]);
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it == mid.end()) {
        it = mid.emplace(key, lin.node_count() + static_cast<int>(extra.size())).first;
        extra.push_back(0.5 * (lin.nodes.row(a) + lin.nodes.row(b)).transpose());
        ends.push_back(key);
      }
      q.tets(e, 4 + k) = it->second;
    }
  }
  q.nodes.resize(lin.node_count() + static_cast<Eigen::Index>(extra.size()), 3);
  q.nodes.topRows(lin.node_count()) = lin.nodes;
  for (std::size_t k = 0; k < extra.size(); ++k)
    q.nodes.row(lin.node_count() + static_cast<Eigen::Index>(k)) = extra[k];
  for (const auto& [name, nodes] : lin.node_sets) {
    std::vector<char> in(static_cast<std::size_t>(lin.node_count()), 0);
    for (int n : nodes) in[static_cast<std::size_t>(n)] = 1;
    auto set = nodes;
    if (name != "rim" && name != "dots")
      for (std::size_t k = 0; k < ends.size(); ++k)
        if (in[static_cast<std::size_t>(ends[k].first)] && in[static_cast<std::size_t>(ends[k].second)])
          set.push_back(lin.node_count() + static_cast<int>(k));
    q.node_sets[name] = set;
  }
  return q;
}

// Clamped disc of radius a, thickness t (top face z = 0, bottom z = -t): `rings` rings of
// triangles (ring k has 6k nodes, a node at the centre and at (k h, 0)), `layers` prism layers.
// Node sets: "clamp" (r = a), "top", "bottom", "rim" (16 top rim nodes when rings % ... else all).
inline mesh::TetMesh disc_mesh(double a, double t, int rings, int layers) {
  std::vector<Eigen::Vector2d> pts{{0, 0}};
  std::vector<int> ring_start{0};
  for (int k = 1; k <= rings; ++k) {
    ring_start.push_back(static_cast<int>(pts.size()));
    const int n = 6 * k;
    for (int j = 0; j < n; ++j) {
      const double th = 2 * std::numbers::pi * j / n;
      pts.emplace_back(a * k / rings * std::cos(th), a * k / rings * std::sin(th));
    }
  }
  // Triangles between ring k-1 and ring k, by walking both rings by angle.
  std::vector<std::array<int, 3>> tris;
  for (int k = 1; k <= rings; ++k) {
    const int ni = k == 1 ? 1 : 6 * (k - 1), no = 6 * k;
    const int si = ring_start[static_cast<std::size_t>(k - 1)], so = ring_start[static_cast<std::size_t>(k)];
    int i = ni == 1 ? 1 : 0, o = 0;  // the centre fans out without advancing
    while (i < ni || o < no) {
      const double ai = ni == 1 ? 1e9 : static_cast<double>(i + 1) / ni;
      const double ao = static_cast<double>(o + 1) / no;
      const int in0 = si + (ni == 1 ? 0 : i % ni), on0 = so + o % no;
      if (ao <= ai + 1e-12 && o < no) {
        tris.push_back({in0, on0, so + (o + 1) % no});
        ++o;
      } else {
        tris.push_back({in0, on0, si + (i + 1) % ni});
        ++i;
      }
    }
  }
  const int np = static_cast<int>(pts.size());
  Eigen::MatrixX3d P(np * (layers + 1), 3);
  for (int l = 0; l <= layers; ++l)
    for (int j = 0; j < np; ++j)
      P.row(l * np + j) << pts[static_cast<std::size_t>(j)].x(), pts[static_cast<std::size_t>(j)].y(),
          -t + t * l / layers;
  std::vector<std::array<int, 4>> tets;
  for (int l = 0; l < layers; ++l)
    for (const auto& tr : tris) split_prism({tr[0] + l * np, tr[1] + l * np, tr[2] + l * np}, np, P, tets);
  mesh::TetMesh m = finish(P, tets);
  for (int n = 0; n < m.node_count(); ++n) {
    const double r = P.row(n).head<2>().norm();
    if (r > a * (1 - 1e-9)) m.node_sets["clamp"].push_back(n);
    if (std::abs(P(n, 2)) < 1e-12) m.node_sets["top"].push_back(n);
    if (std::abs(P(n, 2) + t) < 1e-12) m.node_sets["bottom"].push_back(n);
    if (r > a * (1 - 1e-9) && std::abs(P(n, 2)) < 1e-12) m.node_sets["rim"].push_back(n);
  }
  return m;
}

}  // namespace beatsim::fem::test
