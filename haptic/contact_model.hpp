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

  // What the paper's collision test (CollisionMode::paper) needs, section 4.2. The model stage sets
  // paper_vertex (the surface vertices of the 31 dots and 16 rim nodes; of the tracked points on
  // the heart patch); prepare_contact_model fills the rest from the surface at this solve.
  std::vector<int> paper_vertex;
  std::vector<Eigen::Vector3d> paper_nodes;    // their positions, mm
  std::vector<Eigen::Vector3d> paper_normals;  // outward vertex normals (area-weighted face normals)
  std::vector<int> paper_face, paper_corner;   // a face holding each node and its corner there

  // The Roark oracle (ForceSource::roark, paper eq. 4.1), linear in the deflection for a fixed load
  // point: its compliance y/W (mm/N) at the contact point of this refresh, and at each paper node.
  // Stored as compliance, not stiffness, because it is 0 (rigid) at the rim. Set by the model
  // stage; roark_valid false: the stage has no plate (the loop then refuses ForceSource::roark).
  bool roark_valid = false;
  double roark_compliance = 0;                 // mm/N at the contact point
  std::vector<double> paper_roark_compliance;  // mm/N per paper node (or empty)
};

// Checks the local model (finite, symmetric, positive definite on its block, nodes on the surface)
// and the paper and Roark fields (vertices in range, compliances finite and >= 0), fills
// compliance, local_slot and the paper nodes' positions, normals and faces, and sets valid. Returns valid.
// Producer side (may allocate).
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
