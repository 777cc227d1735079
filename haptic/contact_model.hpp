// haptic/contact_model.hpp
// What one 30 Hz solve hands the 1 kHz loop: the Norton-equivalent LocalModel of the contact nodes
// (fem/local_model.hpp, [AH98]), its compliance, and the surface as that solve left it. The
// producer fills it (prepare_contact_model) and publishes it through a LatestValue slot; the loop
// only reads it.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "fem/local_model.hpp"
#include "haptic/surface.hpp"

namespace beatsim::haptic {

struct ContactModel {
  fem::LocalModel local;
  // C = (K*_cc)^-1 (mm/N) on the used block: the displacement of c under unit nodal loads with the
  // other contact nodes free. Filled by prepare_contact_model.
  fem::LocalModel::Matrix compliance = fem::LocalModel::Matrix::Zero();
  Surface surface;              // positions at the solve (rest + u0); topology fixed between refreshes
  std::vector<int> local_slot;  // per surface vertex: its index in local.nodes, or -1
  double time = 0;              // s, session clock, time stamp of the tracked frame behind the solve
  bool valid = false;
};

// Checks the local model (finite, symmetric, positive definite on its block, nodes on the surface),
// fills compliance and local_slot and sets valid. Returns valid. Producer side (may allocate).
bool prepare_contact_model(ContactModel& model);

// The contact law at one point of the surface, barycentric weights w in face f, from the nodal
// Norton model by virtual work: a point force F loads the nodes with w_i F, the point moves by
// sum_i w_i du_i, so its compliance is W^T C W. Its source is the point force whose distribution
// W F best matches the nodal forces, F0 = W^T f_c0 / W^T W (the paper's step 4 interpolates the
// nodal forces; this normalisation makes a load the solve distributed come back exactly, and at a
// node it is that node's force). Vertices outside c are held (zero compliance, no source).
struct PointLaw {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       // the surface point at the solve, mm
  Eigen::Matrix3d compliance = Eigen::Matrix3d::Zero();  // mm/N
  Eigen::Vector3d source = Eigen::Vector3d::Zero();      // N, force the point carries at the solve
  int covered = 0;                                       // corners of f inside c
};
PointLaw point_law(const ContactModel& model, int face, const Eigen::Vector3d& w);

}  // namespace beatsim::haptic
