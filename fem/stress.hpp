// fem/stress.hpp
// Strain and stress recovery on the whole mesh: the strain, the stress (Voigt) and its von Mises
// equivalent at each element's centroid, from a displacement field.
#pragma once

#include <Eigen/Core>

#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::fem {

// u: 3N displacements (mm). Returns #T by 6 centroid strains (xx yy zz yz xz xy, engineering
// shear strains gamma = 2 eps_ij, dimensionless).
Eigen::MatrixXd element_strains(const mesh::TetMesh& mesh, const Eigen::VectorXd& u);

// u: 3N displacements (mm). Returns #T by 6 centroid stresses (xx yy zz yz xz xy, MPa).
Eigen::MatrixXd element_stresses(const mesh::TetMesh& mesh, const mesh::Material& material,
                                 const Eigen::VectorXd& u);

// #T von Mises stresses at the element centroids (MPa).
Eigen::VectorXd element_von_mises(const mesh::TetMesh& mesh, const mesh::Material& material,
                                  const Eigen::VectorXd& u);

}  // namespace beatsim::fem
