#include "fem/surface.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "fem/element.hpp"

namespace beatsim::fem {
namespace {

// Faces of a tet as corner triples with the mid-edge node (local index) of each face edge.
struct Face {
  std::array<int, 3> corner;
  std::array<int, 3> mid;  // mid-edge nodes of edges (c0,c1), (c1,c2), (c0,c2)
};
// VTK mid-edge order: 4:(0,1) 5:(1,2) 6:(0,2) 7:(0,3) 8:(1,3) 9:(2,3)
constexpr std::array<Face, 4> kFaces = {
    {{{0, 1, 2}, {4, 5, 6}}, {{0, 1, 3}, {4, 8, 7}}, {{0, 2, 3}, {6, 9, 7}}, {{1, 2, 3}, {5, 9, 8}}}};

}  // namespace

Eigen::VectorXd pressure_patch_load(const mesh::TetMesh& mesh, const std::vector<int>& face_set,
                                    const Eigen::Vector2d& centre, double radius, double total,
                                    const Eigen::Vector3d& direction, double* area) {
  std::vector<char> in(static_cast<std::size_t>(mesh.node_count()), 0);
  for (int n : face_set) in[static_cast<std::size_t>(n)] = 1;
  // Boundary faces appear once among all tet faces.
  std::map<std::array<int, 3>, std::pair<int, int>> faces;  // sorted corners -> (tet, face)
  for (int e = 0; e < mesh.tet_count(); ++e)
    for (int f = 0; f < 4; ++f) {
      const auto& F = kFaces[static_cast<std::size_t>(f)];
      std::array<int, 3> c;
      for (int k = 0; k < 3; ++k)
        c[static_cast<std::size_t>(k)] = mesh.tets(e, F.corner[static_cast<std::size_t>(k)]);
      if (!in[static_cast<std::size_t>(c[0])] || !in[static_cast<std::size_t>(c[1])] ||
          !in[static_cast<std::size_t>(c[2])])
        continue;
      std::sort(c.begin(), c.end());
      auto [it, fresh] = faces.emplace(c, std::make_pair(e, f));
      if (!fresh) it->second.first = -1;  // interior face
    }
  const bool quadratic = mesh.tets.cols() == 10;
  Eigen::VectorXd load = Eigen::VectorXd::Zero(3 * mesh.node_count());
  double A = 0;
  for (const auto& [key, tf] : faces) {
    if (tf.first < 0) continue;
    const auto& F = kFaces[static_cast<std::size_t>(tf.second)];
    const Eigen::Vector3d a = mesh.nodes.row(key[0]), b = mesh.nodes.row(key[1]), c = mesh.nodes.row(key[2]);
    const Eigen::Vector3d g = (a + b + c) / 3;
    if ((g.head<2>() - centre).norm() > radius) continue;
    const double area_f = 0.5 * (b - a).cross(c - a).norm();
    A += area_f;
    for (int k = 0; k < 3; ++k) {
      const int node = quadratic ? mesh.tets(tf.first, F.mid[static_cast<std::size_t>(k)])
                                 : mesh.tets(tf.first, F.corner[static_cast<std::size_t>(k)]);
      load.segment<3>(3 * node) += (area_f / 3) * direction;
    }
  }
  if (A <= 0)
    throw std::invalid_argument("pressure patch: no top face within " + std::to_string(radius) + " mm of (" +
                                std::to_string(centre.x()) + ", " + std::to_string(centre.y()) + ")");
  if (area) *area = A;
  return load * (total / A);
}

Eigen::Vector3d displacement_at(const mesh::TetMesh& mesh, const Eigen::VectorXd& u,
                                const Eigen::Vector3d& x) {
  const int n = static_cast<int>(mesh.tets.cols());
  int best = -1;
  double best_min = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_xi = Eigen::Vector3d::Zero();
  for (int e = 0; e < mesh.tet_count(); ++e) {
    const Eigen::Vector3d x0 = mesh.nodes.row(mesh.tets(e, 0));
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) J.col(k) = mesh.nodes.row(mesh.tets(e, k + 1)).transpose() - x0;
    const Eigen::Vector3d xi = J.inverse() * (x - x0);
    const double m = std::min({xi(0), xi(1), xi(2), 1 - xi.sum()});
    if (m > best_min) {
      best_min = m;
      best = e;
      best_xi = xi;
    }
    if (m >= 0) break;
  }
  if (best < 0 || best_min < -1e-6)
    throw std::invalid_argument("displacement_at: point (" + std::to_string(x.x()) + ", " +
                                std::to_string(x.y()) + ", " + std::to_string(x.z()) +
                                ") is outside the mesh");
  Eigen::VectorXd N;
  Eigen::MatrixX3d dN;
  shape_functions(n, best_xi, N, dN);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int a = 0; a < n; ++a) v += N(a) * u.segment<3>(3 * mesh.tets(best, a));
  return v;
}

std::vector<int> nodes_within(const mesh::TetMesh& mesh, const std::vector<int>& set,
                              const Eigen::Vector2d& centre, double radius) {
  std::vector<int> out;
  for (int n : set)
    if ((mesh.nodes.row(n).head<2>().transpose() - centre).norm() <= radius) out.push_back(n);
  return out;
}

}  // namespace beatsim::fem
