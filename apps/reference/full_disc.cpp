// apps/reference/full_disc.cpp
// The half model mirrored to the full disc, as linear tetrahedra for viewing (.vtu).
#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "apps/reference/reference.hpp"

namespace beatsim::reference {

namespace {

// Node ids of the full disc: index [copy][half id] -> new id, -1 where none.
using CopyIds = std::array<std::vector<int>, 2>;
// The half model's node each full-disc node copies: (half id, mirrored).
using Sources = std::vector<std::pair<int, int>>;

// Corner nodes (even half-indices) of the half model, then the mirror copies of those off the
// symmetry plane; the top ones form the node set "top".
CopyIds number_corner_nodes(const HalfDiscMesh& m, Sources& sources, mesh::TetMesh& out) {
  CopyIds id{std::vector<int>(static_cast<std::size_t>(m.nodes.rows()), -1),
             std::vector<int>(static_cast<std::size_t>(m.nodes.rows()), -1)};
  for (int copy = 0; copy < 2; ++copy)
    for (int k = 0; k < m.nk; k += 2)
      for (int j = 0; j < m.nj; j += 2)
        for (int i = 0; i < m.ni; i += 2) {
          const int h = m.at(i, j, k);
          const bool on_plane = j == 0 || i == 0 || i == m.ni - 1;
          auto& slot = id[static_cast<std::size_t>(copy)][static_cast<std::size_t>(h)];
          if (slot >= 0) continue;
          if (copy == 1 && on_plane) {
            slot = id[0][static_cast<std::size_t>(h)];
            continue;
          }
          slot = static_cast<int>(sources.size());
          sources.emplace_back(h, copy);
          if (k == m.nk - 1) out.node_sets["top"].push_back(slot);
        }
  return id;
}

// The full disc's node positions and displacements in the world frame.
void place_world_nodes(const ReferenceResult& r, const Sources& sources, mesh::TetMesh& out,
                       std::vector<Eigen::MatrixX3d>& displacement) {
  const HalfDiscMesh& m = *r.mesh;
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(m.phi).toRotationMatrix();
  auto world = [&](const Eigen::Vector3d& v, bool mirrored) {
    const Eigen::Vector2d w = rot * Eigen::Vector2d(v.x(), mirrored ? -v.y() : v.y());
    return Eigen::Vector3d(w.x(), w.y(), v.z());
  };
  out.nodes.resize(static_cast<Eigen::Index>(sources.size()), 3);
  displacement.assign(r.rows.size(), Eigen::MatrixX3d(out.nodes.rows(), 3));
  for (std::size_t n = 0; n < sources.size(); ++n) {
    const auto [h, mirrored] = sources[n];
    out.nodes.row(static_cast<Eigen::Index>(n)) = world(m.nodes.row(h).transpose(), mirrored).transpose();
    for (std::size_t row = 0; row < r.rows.size(); ++row)
      displacement[row].row(static_cast<Eigen::Index>(n)) =
          world(r.displacement[row].row(h).transpose(), mirrored).transpose();
  }
}

// Each index cell split into six tetrahedra about its diagonal 0-6 (conforming on a structured
// grid); the cells collapsed onto the load axis lose their degenerate tetrahedra.
void split_cells_into_tets(const HalfDiscMesh& m, const CopyIds& id, mesh::TetMesh& out) {
  static constexpr int split[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                      {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
  std::vector<Eigen::Vector4i> tets;
  for (int copy = 0; copy < 2; ++copy)
    for (int K = 0; K + 2 < m.nk; K += 2)
      for (int J = 0; J + 2 < m.nj; J += 2)
        for (int I = 0; I + 2 < m.ni; I += 2) {
          const int ci[4] = {I, I, I + 2, I + 2}, cj[4] = {J, J + 2, J + 2, J};
          int c[8];
          for (int q = 0; q < 4; ++q) {
            c[q] = id[static_cast<std::size_t>(copy)][static_cast<std::size_t>(m.at(ci[q], cj[q], K))];
            c[q + 4] =
                id[static_cast<std::size_t>(copy)][static_cast<std::size_t>(m.at(ci[q], cj[q], K + 2))];
          }
          for (const auto& s : split) {
            Eigen::Vector4i t(c[s[0]], c[s[1]], c[s[2]], c[s[3]]);
            const Eigen::Vector3d p0 = out.nodes.row(t[0]).transpose();
            const double vol = (out.nodes.row(t[1]).transpose() - p0)
                                   .cross(out.nodes.row(t[2]).transpose() - p0)
                                   .dot(out.nodes.row(t[3]).transpose() - p0);
            if (std::abs(vol) < 1e-12) continue;  // collapsed onto the axis
            if (vol < 0) std::swap(t[1], t[2]);
            tets.push_back(t);
          }
        }
  out.tets.resize(static_cast<Eigen::Index>(tets.size()), 4);
  for (std::size_t t = 0; t < tets.size(); ++t)
    out.tets.row(static_cast<Eigen::Index>(t)) = tets[t].transpose();
}

}  // namespace

mesh::TetMesh full_disc(const ReferenceResult& r, std::vector<Eigen::MatrixX3d>& displacement) {
  if (!r.has_field()) throw std::invalid_argument("reference: this result has no displacement field");
  mesh::TetMesh out;
  Sources sources;
  const CopyIds id = number_corner_nodes(*r.mesh, sources, out);
  place_world_nodes(r, sources, out, displacement);
  split_cells_into_tets(*r.mesh, id, out);
  return out;
}

}  // namespace beatsim::reference
