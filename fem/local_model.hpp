// fem/local_model.hpp
// The Norton-equivalent local model handed from the 30 Hz FEM solve to the 1 kHz haptic loop
// (Astley & Hayward 1998, [AH98] in the paper): for the contact node set c,
//   f_c = K*_cc (u_c - u_c0) + f_c0,
// with K*_cc the stiffness condensed onto c (fem/condensation.hpp), u_c0 the displacement of the
// contact nodes in the last full solve and f_c0 the force they carried there. Exact for the linear
// model. A fixed-capacity value with no heap memory, so it can be copied through a latest-value
// slot and evaluated in O(|c|^2) without allocation.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace beatsim::fem {

struct LocalModel {
  static constexpr int kMaxNodes = 12;
  static constexpr int kMaxDofs = 3 * kMaxNodes;
  using Matrix = Eigen::Matrix<double, kMaxDofs, kMaxDofs>;
  using Vector = Eigen::Matrix<double, kMaxDofs, 1>;

  int count = 0;                                  // |c|, number of contact nodes in use
  std::array<int, kMaxNodes> nodes{};             // mesh node ids of c
  std::array<Eigen::Vector3d, kMaxNodes> rest{};  // rest positions of c (world, mm)
  Matrix stiffness = Matrix::Zero();              // K*_cc (N/mm); top-left 3 count x 3 count in use
  Vector u0 = Vector::Zero();                     // u_c0 (mm), node-major: x0 y0 z0 x1 ...
  Vector f0 = Vector::Zero();                     // f_c0 (N), force applied to the nodes in that solve
  double time = 0;                                // s, time of the solve that produced it
  std::uint64_t sequence = 0;                     // increments with every refresh; 0 = never solved

  // f_c for contact displacements u (node-major, first 3 count entries used). No allocation.
  void force(const Vector& u, Vector& f) const {
    const int n = 3 * count;
    f.head(n).noalias() = stiffness.topLeftCorner(n, n) * (u.head(n) - u0.head(n));
    f.head(n) += f0.head(n);
  }
};

}  // namespace beatsim::fem
