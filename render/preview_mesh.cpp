// render/preview_mesh.cpp
#include "render/preview_mesh.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace beatsim::render {

mesh::TetMesh preview_mesh(const mesh::Scene& scene, int nx, int ny, int nz) {
  if (nx < 1 || ny < 1 || nz < 1)
    throw std::invalid_argument("preview_mesh: cell counts must be >= 1, got " + std::to_string(nx) + "x" +
                                std::to_string(ny) + "x" + std::to_string(nz));
  const bool membrane = scene.kind == mesh::SceneKind::membrane;
  const double A = membrane ? scene.membrane.radius : scene.heart.length / 2;
  const double B = membrane ? scene.membrane.radius : scene.heart.width / 2;
  const double thickness = membrane ? scene.membrane.thickness : scene.heart.thickness;
  const double dome = membrane ? 0.0 : scene.heart.dome_height;

  mesh::TetMesh m;
  const int px = nx + 1, py = ny + 1, pz = nz + 1;
  auto id = [&](int i, int j, int k) { return (k * py + j) * px + i; };
  m.nodes.resize(px * py * pz, 3);
  std::vector<int>& top = m.node_sets["top"];
  for (int k = 0; k < pz; ++k)
    for (int j = 0; j < py; ++j)
      for (int i = 0; i < px; ++i) {
        const double u = -1 + 2.0 * i / nx, v = -1 + 2.0 * j / ny;
        // Elliptical grid map of the square onto the unit disc (Fong 2014), then scaled to A, B.
        const double xd = u * std::sqrt(1 - v * v / 2), yd = v * std::sqrt(1 - u * u / 2);
        const double x = A * xd, y = B * yd;
        const double z_top = dome * (1 - xd * xd - yd * yd);
        const double z = z_top - thickness * (1 - static_cast<double>(k) / nz);
        m.nodes.row(id(i, j, k)) << x, y, z;
        if (k == nz) top.push_back(id(i, j, k));
      }
  // Kuhn split of the unit cube along the main diagonal 0-7: 6 tets, conforming between cells.
  static constexpr std::array<std::array<int, 4>, 6> kKuhn{
      {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}}};
  m.tets.resize(6 * nx * ny * nz, 4);
  int t = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        std::array<int, 8> c{};
        for (int b = 0; b < 8; ++b)
          c[static_cast<size_t>(b)] = id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
        for (const auto& tet : kKuhn) {
          std::array<int, 4> v{c[static_cast<size_t>(tet[0])], c[static_cast<size_t>(tet[1])],
                               c[static_cast<size_t>(tet[2])], c[static_cast<size_t>(tet[3])]};
          const Eigen::Vector3d a = m.nodes.row(v[1]) - m.nodes.row(v[0]);
          const Eigen::Vector3d b = m.nodes.row(v[2]) - m.nodes.row(v[0]);
          const Eigen::Vector3d d = m.nodes.row(v[3]) - m.nodes.row(v[0]);
          if (a.cross(b).dot(d) < 0) std::swap(v[1], v[2]);  // TetMesh contract: positive orientation
          for (int q = 0; q < 4; ++q) m.tets(t, q) = v[static_cast<size_t>(q)];
          ++t;
        }
      }
  return m;
}

}  // namespace beatsim::render
