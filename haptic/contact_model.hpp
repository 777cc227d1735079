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
// Norton model by virtual work: a point force F loads the nodes with W F (W: 3|c| by 3, blocks
// w_i I), the point moves by W^T du, so its compliance is W^T C W. The solve's contact loads f_c0
// (the stylus's own load, which the session feeds back) are replaced by the current stylus force:
// du = C (W F - f_c0), so the point sits at  p + W^T C (W F - f_c0). unloaded = W^T C f_c0 is how
// far it springs back without them; anchor = p - unloaded is where the point would be with no
// stylus load, which for the linear model does not change when a refresh only re-linearises.
// Vertices outside c are held (zero compliance).
struct PointLaw {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       // the surface point at the solve, mm
  Eigen::Matrix3d compliance = Eigen::Matrix3d::Zero();  // W^T C W, mm/N
  Eigen::Vector3d unloaded = Eigen::Vector3d::Zero();    // W^T C f_c0, mm
  int covered = 0;                                       // corners of f inside c
  Eigen::Vector3d anchor() const { return point - unloaded; }
};
PointLaw point_law(const ContactModel& model, int face, const Eigen::Vector3d& w);

}  // namespace beatsim::haptic
