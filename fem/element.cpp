#include "fem/element.hpp"

#include <Eigen/LU>

#include <array>
#include <cmath>
#include <string>

namespace beatsim::fem {
namespace {

// Barycentric gradients of L0..L3 with respect to (L1, L2, L3).
const std::array<Eigen::Vector3d, 4> kGradL = {Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 0, 0),
                                               Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)};
// VTK_QUADRATIC_TETRA mid-edge order.
constexpr std::array<std::array<int, 2>, 6> kEdges = {{{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}};

std::string where(int index) { return index >= 0 ? "element " + std::to_string(index) : "element"; }

}  // namespace

Matrix6d elasticity_matrix(double E, double nu) {
  if (!(E > 0 && std::isfinite(E)) || !(nu > -1 && nu < 0.5))
    throw std::invalid_argument("material: need E > 0 and -1 < nu < 0.5, got E = " + std::to_string(E) +
                                ", nu = " + std::to_string(nu));
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  const double mu = E / (2 * (1 + nu));
  Matrix6d D = Matrix6d::Zero();
  D.topLeftCorner<3, 3>().setConstant(lambda);
  D.topLeftCorner<3, 3>().diagonal().array() += 2 * mu;
  D.bottomRightCorner<3, 3>().diagonal().setConstant(mu);
  return D;
}

void shape_functions(int n, const Eigen::Vector3d& xi, Eigen::VectorXd& N, Eigen::MatrixX3d& dN) {
  const std::array<double, 4> L = {1 - xi.sum(), xi(0), xi(1), xi(2)};
  N.resize(n);
  dN.resize(n, 3);
  if (n == 4) {
    for (int i = 0; i < 4; ++i) {
      N(i) = L[i];
      dN.row(i) = kGradL[i].transpose();
    }
    return;
  }
  if (n != 10)
    throw std::invalid_argument("shape_functions: elements have 4 or 10 nodes, got " + std::to_string(n));
  for (int i = 0; i < 4; ++i) {
    N(i) = L[i] * (2 * L[i] - 1);
    dN.row(i) = (4 * L[i] - 1) * kGradL[i].transpose();
  }
  for (int e = 0; e < 6; ++e) {
    const int i = kEdges[e][0], j = kEdges[e][1];
    N(4 + e) = 4 * L[i] * L[j];
    dN.row(4 + e) = 4 * (L[j] * kGradL[i] + L[i] * kGradL[j]).transpose();
  }
}

double strain_displacement(const Eigen::MatrixX3d& X, const Eigen::Vector3d& xi, Eigen::MatrixXd& B,
                           int index) {
  const int n = static_cast<int>(X.rows());
  Eigen::VectorXd N;
  Eigen::MatrixX3d dN;
  shape_functions(n, xi, N, dN);
  const Eigen::Matrix3d J = X.transpose() * dN;  // J_kl = d x_k / d xi_l
  const double det = J.determinant();
  // Relative tolerance against the element's size: det J ~ h^3 for a healthy element.
  const double h = (X.colwise().maxCoeff() - X.colwise().minCoeff()).maxCoeff();
  if (!std::isfinite(det) || !(det > 1e-10 * h * h * h))
    throw ElementError(where(index) + (det < 0 ? " is inverted" : " is degenerate") +
                       " (det J = " + std::to_string(det) + ", size " + std::to_string(h) + " mm)");
  const Eigen::MatrixX3d G = dN * J.inverse();  // dN/dx, n by 3
  B.setZero(6, 3 * n);
  for (int a = 0; a < n; ++a) {
    const double gx = G(a, 0), gy = G(a, 1), gz = G(a, 2);
    B(0, 3 * a) = gx;
    B(1, 3 * a + 1) = gy;
    B(2, 3 * a + 2) = gz;
    B(3, 3 * a + 1) = gz;
    B(3, 3 * a + 2) = gy;
    B(4, 3 * a) = gz;
    B(4, 3 * a + 2) = gx;
    B(5, 3 * a) = gy;
    B(5, 3 * a + 1) = gx;
  }
  return det;
}

void element_stiffness(const Eigen::MatrixX3d& X, const Matrix6d& D, Eigen::MatrixXd& K, int index) {
  const int n = static_cast<int>(X.rows());
  K.setZero(3 * n, 3 * n);
  Eigen::MatrixXd B;
  if (n == 4) {
    const double det = strain_displacement(X, Eigen::Vector3d(0.25, 0.25, 0.25), B, index);
    K.noalias() = (det / 6.0) * B.transpose() * D * B;
    return;
  }
  // 4-point rule, degree 2 (Keast): points (a, b, b, b) and permutations, weight 1/24 each.
  constexpr double a = 0.5854101966249685, b = 0.1381966011250105;
  const std::array<Eigen::Vector3d, 4> pts = {Eigen::Vector3d(b, b, b), Eigen::Vector3d(a, b, b),
                                              Eigen::Vector3d(b, a, b), Eigen::Vector3d(b, b, a)};
  for (const auto& xi : pts) {
    const double det = strain_displacement(X, xi, B, index);
    K.noalias() += (det / 24.0) * B.transpose() * D * B;
  }
}

Vector6d element_strain(const Eigen::MatrixX3d& X, const Eigen::VectorXd& ue, const Eigen::Vector3d& xi) {
  Eigen::MatrixXd B;
  strain_displacement(X, xi, B);
  return B * ue;
}

Vector6d element_stress(const Eigen::MatrixX3d& X, const Matrix6d& D, const Eigen::VectorXd& ue,
                        const Eigen::Vector3d& xi) {
  return D * element_strain(X, ue, xi);
}

double von_mises(const Vector6d& s) {
  const double d01 = s(0) - s(1), d12 = s(1) - s(2), d20 = s(2) - s(0);
  return std::sqrt(0.5 * (d01 * d01 + d12 * d12 + d20 * d20) + 3 * (s(3) * s(3) + s(4) * s(4) + s(5) * s(5)));
}

}  // namespace beatsim::fem
