// fem/element.hpp
// Linear isotropic elasticity on 4-node and 10-node tetrahedra (small strain, Voigt notation
// xx yy zz yz xz xy with engineering shear strains). Shape functions in barycentric coordinates
// L0..L3 (Zienkiewicz & Taylor, The Finite Element Method, vol. 1, ch. 8): corners N_i = L_i for
// the 4-node element; N_i = L_i (2 L_i - 1) and mid-edge N_ij = 4 L_i L_j for the 10-node element,
// mid-edge nodes in VTK_QUADRATIC_TETRA order (0,1) (1,2) (0,2) (0,3) (1,3) (2,3).
#pragma once

#include <Eigen/Core>

#include <stdexcept>

namespace beatsim::fem {

// Thrown for an element that is degenerate (zero volume) or inverted (negative Jacobian).
class ElementError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Isotropic elasticity matrix D (MPa), stress = D strain. Throws std::invalid_argument unless
// E > 0 and -1 < nu < 0.5.
Matrix6d elasticity_matrix(double E, double nu);

// Shape function values (n) and derivatives with respect to (L1, L2, L3) (#n by 3) at barycentric
// point (L1, L2, L3) (L0 = 1 - L1 - L2 - L3), n = 4 or 10.
void shape_functions(int n, const Eigen::Vector3d& xi, Eigen::VectorXd& N, Eigen::MatrixX3d& dN);

// Strain-displacement matrix B (6 by 3n) at xi, and det J (6 times the volume of a straight
// tetrahedron). X: n by 3 element node positions (mm). Throws ElementError when det J is not
// positive beyond a relative tolerance (index names the element in the message).
double strain_displacement(const Eigen::MatrixX3d& X, const Eigen::Vector3d& xi, Eigen::MatrixXd& B,
                           int index = -1);

// Element stiffness K_e = sum_q w_q det J_q B_q^T D B_q (3n by 3n, N/mm), node-major dofs.
// Quadrature: 1 point (exact) for 4 nodes; the 4-point degree-2 rule for 10 nodes, exact for
// straight-sided elements where B is linear. Throws ElementError for a bad element.
void element_stiffness(const Eigen::MatrixX3d& X, const Matrix6d& D, Eigen::MatrixXd& K, int index = -1);

// Stress (MPa, Voigt) at barycentric point xi from the element displacements u_e (3n, node-major).
Vector6d element_stress(const Eigen::MatrixX3d& X, const Matrix6d& D, const Eigen::VectorXd& ue,
                        const Eigen::Vector3d& xi);

// Strain (Voigt, engineering shear) at xi.
Vector6d element_strain(const Eigen::MatrixX3d& X, const Eigen::VectorXd& ue, const Eigen::Vector3d& xi);

// von Mises equivalent stress of a Voigt stress vector (MPa).
double von_mises(const Vector6d& s);

}  // namespace beatsim::fem
