// mesh/quality.cpp
#include "mesh/quality.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace beatsim::mesh {

double tet_volume(const TetMesh& mesh, int i) {
  const Eigen::Vector3d x0 = mesh.nodes.row(mesh.tets(i, 0));
  const Eigen::Vector3d x1 = mesh.nodes.row(mesh.tets(i, 1));
  const Eigen::Vector3d x2 = mesh.nodes.row(mesh.tets(i, 2));
  const Eigen::Vector3d x3 = mesh.nodes.row(mesh.tets(i, 3));
  return (x1 - x0).cross(x2 - x0).dot(x3 - x0) / 6.0;
}

double total_volume(const TetMesh& mesh) {
  double v = 0;
  for (int i = 0; i < mesh.tet_count(); ++i) v += tet_volume(mesh, i);
  return v;
}

DihedralRange dihedral_range(const TetMesh& mesh) {
  // The dihedral angle at edge (a,b) is the angle between the outward normals of the two faces
  // meeting there, subtracted from pi.
  static constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                       {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  DihedralRange r{180.0, 0.0};
  if (mesh.tet_count() == 0) return DihedralRange{};
  for (int t = 0; t < mesh.tet_count(); ++t) {
    Eigen::Vector3d x[4];
    for (int k = 0; k < 4; ++k) x[k] = mesh.nodes.row(mesh.tets(t, k));
    for (const auto& e : kEdges) {
      const Eigen::Vector3d axis = (x[e[1]] - x[e[0]]).normalized();
      Eigen::Vector3d u = x[e[2]] - x[e[0]];
      Eigen::Vector3d w = x[e[3]] - x[e[0]];
      u -= u.dot(axis) * axis;  // project both opposite corners onto the plane normal to the edge
      w -= w.dot(axis) * axis;
      const double angle = std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / std::numbers::pi;
      r.min_deg = std::min(r.min_deg, angle);
      r.max_deg = std::max(r.max_deg, angle);
    }
  }
  return r;
}

double max_radius_edge_ratio(const TetMesh& mesh) {
  double worst = 0;
  for (int t = 0; t < mesh.tet_count(); ++t) {
    const Eigen::Vector3d x0 = mesh.nodes.row(mesh.tets(t, 0));
    const Eigen::Vector3d a = mesh.nodes.row(mesh.tets(t, 1)).transpose() - x0;
    const Eigen::Vector3d b = mesh.nodes.row(mesh.tets(t, 2)).transpose() - x0;
    const Eigen::Vector3d c = mesh.nodes.row(mesh.tets(t, 3)).transpose() - x0;
    // Circumcentre offset from x0 (Shewchuk, "Lecture notes on Delaunay mesh generation"):
    // (|a|^2 b x c + |b|^2 c x a + |c|^2 a x b) / (2 a . (b x c)).
    const double det = 2 * a.dot(b.cross(c));
    const Eigen::Vector3d centre =
        (a.squaredNorm() * b.cross(c) + b.squaredNorm() * c.cross(a) + c.squaredNorm() * a.cross(b)) / det;
    const double shortest =
        std::sqrt(std::min({a.squaredNorm(), b.squaredNorm(), c.squaredNorm(), (b - a).squaredNorm(),
                            (c - a).squaredNorm(), (c - b).squaredNorm()}));
    worst = std::max(worst, centre.norm() / shortest);
  }
  return worst;
}

}  // namespace beatsim::mesh
