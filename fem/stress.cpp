#include "fem/stress.hpp"

#include <stdexcept>

#include "fem/element.hpp"

namespace beatsim::fem {

Eigen::MatrixXd element_strains(const mesh::TetMesh& mesh, const Eigen::VectorXd& u) {
  if (u.size() != 3 * mesh.node_count())
    throw std::invalid_argument("element strains/stresses: u has the wrong size");
  const int n = static_cast<int>(mesh.tets.cols());
  Eigen::MatrixXd E(mesh.tet_count(), 6);
  Eigen::MatrixX3d X(n, 3);
  Eigen::VectorXd ue(3 * n);
  for (int e = 0; e < mesh.tet_count(); ++e) {
    for (int a = 0; a < n; ++a) {
      X.row(a) = mesh.nodes.row(mesh.tets(e, a));
      ue.segment<3>(3 * a) = u.segment<3>(3 * mesh.tets(e, a));
    }
    E.row(e) = element_strain(X, ue, Eigen::Vector3d::Constant(0.25)).transpose();
  }
  return E;
}

Eigen::MatrixXd element_stresses(const mesh::TetMesh& mesh, const mesh::Material& material,
                                 const Eigen::VectorXd& u) {
  // sigma = D eps per element; D is symmetric, so the rows are eps^T D.
  return element_strains(mesh, u) * elasticity_matrix(material.E, material.nu);
}

Eigen::VectorXd element_von_mises(const mesh::TetMesh& mesh, const mesh::Material& material,
                                  const Eigen::VectorXd& u) {
  const Eigen::MatrixXd S = element_stresses(mesh, material, u);
  Eigen::VectorXd vm(S.rows());
  for (Eigen::Index e = 0; e < S.rows(); ++e) vm(e) = von_mises(S.row(e).transpose());
  return vm;
}

}  // namespace beatsim::fem
