#include "fem/stiffness.hpp"

#include <string>
#include <vector>

#include "fem/element.hpp"

namespace beatsim::fem {

void check_mesh(const mesh::TetMesh& mesh) {
  if (mesh.tets.cols() != 4 && mesh.tets.cols() != 10)
    throw std::invalid_argument("mesh: tets need 4 or 10 columns, got " + std::to_string(mesh.tets.cols()));
  if (mesh.tet_count() == 0) throw std::invalid_argument("mesh: no tetrahedra");
  if (!mesh.nodes.allFinite()) throw std::invalid_argument("mesh: non-finite node positions");
  if (mesh.tets.minCoeff() < 0 || mesh.tets.maxCoeff() >= mesh.node_count())
    throw std::invalid_argument("mesh: node id out of range [0, " + std::to_string(mesh.node_count()) + ")");
}

Eigen::SparseMatrix<double> assemble_stiffness(const mesh::TetMesh& mesh, const mesh::Material& material) {
  check_mesh(mesh);
  const Matrix6d D = elasticity_matrix(material.E, material.nu);
  const int n = static_cast<int>(mesh.tets.cols());
  const int ndof = 3 * mesh.node_count();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(mesh.tet_count()) * 9 * n * n);
  Eigen::MatrixX3d X(n, 3);
  Eigen::MatrixXd Ke;
  for (int e = 0; e < mesh.tet_count(); ++e) {
    for (int a = 0; a < n; ++a) X.row(a) = mesh.nodes.row(mesh.tets(e, a));
    element_stiffness(X, D, Ke, e);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            triplets.emplace_back(3 * mesh.tets(e, a) + i, 3 * mesh.tets(e, b) + j, Ke(3 * a + i, 3 * b + j));
  }
  Eigen::SparseMatrix<double> K(ndof, ndof);
  K.setFromTriplets(triplets.begin(), triplets.end());
  return K;
}

}  // namespace beatsim::fem
