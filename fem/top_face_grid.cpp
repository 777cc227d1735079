#include "fem/top_face_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

namespace beatsim::fem {
namespace {

// Faces of a tetrahedron by corner ids, and the VTK_QUADRATIC_TETRA mid-edge slot of each corner pair.
constexpr std::array<std::array<int, 3>, 4> kFaces{{{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {0, 2, 3}}};
int mid_edge(int a, int b) {
  if (a > b) std::swap(a, b);
  if (a == 0 && b == 1) return 4;
  if (a == 1 && b == 2) return 5;
  if (a == 0 && b == 2) return 6;
  if (a == 0 && b == 3) return 7;
  if (a == 1 && b == 3) return 8;
  return 9;  // (2, 3)
}

}  // namespace

TopFaceGrid::TopFaceGrid(const mesh::TetMesh& mesh, const Eigen::VectorXd& u, double half_extent,
                         double spacing, const std::string& face_set)
    : h_(half_extent), spacing_(spacing) {
  if (!(half_extent > 0 && spacing > 0 && half_extent / spacing < 4000))
    throw std::invalid_argument(
        "TopFaceGrid: half extent and spacing must be positive, at most 8000 points a side");
  if (u.size() != 3 * mesh.node_count())
    throw std::invalid_argument("TopFaceGrid: u must hold 3 values per node");
  const std::vector<int>& set = mesh.set(face_set);
  const std::unordered_set<int> on_face(set.begin(), set.end());
  n_ = static_cast<int>(std::floor(2 * h_ / spacing_)) + 1;
  values_.assign(static_cast<std::size_t>(n_) * n_, Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> filled(values_.size(), 0);
  const bool quadratic = mesh.order() == 2;
  auto disp = [&](int node) { return Eigen::Vector3d(u.segment<3>(3 * node)); };

  for (int t = 0; t < mesh.tet_count(); ++t) {
    for (const auto& f : kFaces) {
      const int a = mesh.tets(t, f[0]), b = mesh.tets(t, f[1]), c = mesh.tets(t, f[2]);
      if (!on_face.count(a) || !on_face.count(b) || !on_face.count(c)) continue;
      const Eigen::Vector2d pa = mesh.nodes.row(a).head<2>(), pb = mesh.nodes.row(b).head<2>(),
                            pc = mesh.nodes.row(c).head<2>();
      const double det = (pb - pa).x() * (pc - pa).y() - (pb - pa).y() * (pc - pa).x();
      if (std::abs(det) < 1e-14) continue;
      const int mab = quadratic ? mesh.tets(t, mid_edge(f[0], f[1])) : -1;
      const int mbc = quadratic ? mesh.tets(t, mid_edge(f[1], f[2])) : -1;
      const int mca = quadratic ? mesh.tets(t, mid_edge(f[2], f[0])) : -1;
      const Eigen::Vector2d lo = pa.cwiseMin(pb).cwiseMin(pc), hi = pa.cwiseMax(pb).cwiseMax(pc);
      const int i0 = std::max(0, static_cast<int>(std::ceil((lo.x() + h_) / spacing_)));
      const int i1 = std::min(n_ - 1, static_cast<int>(std::floor((hi.x() + h_) / spacing_)));
      const int j0 = std::max(0, static_cast<int>(std::ceil((lo.y() + h_) / spacing_)));
      const int j1 = std::min(n_ - 1, static_cast<int>(std::floor((hi.y() + h_) / spacing_)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const Eigen::Vector2d p(-h_ + i * spacing_, -h_ + j * spacing_);
          // Barycentric coordinates of p in (a, b, c).
          const double lb = ((p - pa).x() * (pc - pa).y() - (p - pa).y() * (pc - pa).x()) / det;
          const double lc = ((pb - pa).x() * (p - pa).y() - (pb - pa).y() * (p - pa).x()) / det;
          const double la = 1 - lb - lc;
          if (la < -1e-9 || lb < -1e-9 || lc < -1e-9) continue;
          Eigen::Vector3d v;
          if (quadratic)  // 6-node triangle: corners L(2L-1), mid-edges 4 L_i L_j
            v = la * (2 * la - 1) * disp(a) + lb * (2 * lb - 1) * disp(b) + lc * (2 * lc - 1) * disp(c) +
                4 * la * lb * disp(mab) + 4 * lb * lc * disp(mbc) + 4 * lc * la * disp(mca);
          else
            v = la * disp(a) + lb * disp(b) + lc * disp(c);
          const std::size_t k = static_cast<std::size_t>(j) * n_ + i;
          values_[k] = v.cast<float>();
          if (!filled[k]) filled[k] = 1, ++covered_;
        }
    }
  }
  if (covered_ == 0)
    throw std::invalid_argument("TopFaceGrid: node set '" + face_set + "' covers no grid point");
}

Eigen::Vector3d TopFaceGrid::operator()(double x, double y) const {
  const double gx = (x + h_) / spacing_, gy = (y + h_) / spacing_;
  if (!(gx >= 0 && gy >= 0 && gx <= n_ - 1 && gy <= n_ - 1)) return Eigen::Vector3d::Zero();
  const int i = std::min(static_cast<int>(gx), n_ - 2), j = std::min(static_cast<int>(gy), n_ - 2);
  const float fx = static_cast<float>(gx - i), fy = static_cast<float>(gy - j);
  const auto at = [&](int ii, int jj) { return values_[static_cast<std::size_t>(jj) * n_ + ii]; };
  const Eigen::Vector3f v = (1 - fy) * ((1 - fx) * at(i, j) + fx * at(i + 1, j)) +
                            fy * ((1 - fx) * at(i, j + 1) + fx * at(i + 1, j + 1));
  return v.cast<double>();
}

}  // namespace beatsim::fem
