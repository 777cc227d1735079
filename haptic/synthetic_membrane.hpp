// haptic/synthetic_membrane.hpp
// A fast stand-in for fem's model (`session --vision scripted --model synthetic`, and tests of the
// runtime that must not depend on fem's meshing): the clamped disc as
// a tensioned membrane, K = T L (x) I3 with L the cotangent Laplacian of a ring triangulation
// (Pinkall & Polthier 1993), the rim prescribed by a scripted boundary motion, T chosen so that
// the centre's normal stiffness equals the Roark value the caller passes (paper eq. 4.1). It is a
// linear elastic model with exactly the interface the session needs from fem: a full solve with
// the haptic contact load, the Norton-equivalent LocalModel of the nodes near the contact
// (condensed exactly), and a reference solve with those nodes prescribed to check it.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fem/local_model.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/surface.hpp"

namespace beatsim::haptic {

// Displacement (mm) of a rim vertex with rest position p at time t (s).
using RimMotion = std::function<Eigen::Vector3d(const Eigen::Vector3d& p, double t)>;

// The scripted boundary motion of the session: the clamp rises and tilts like a beating support,
// 1.2 Hz, 1.5 mm lift and 1 mm tilt at the rim.
RimMotion beating_rim(double radius);

struct SyntheticMembraneConfig {
  double radius = 39;             // mm
  int rings = 8;                  // rings of the triangulation (6 k vertices on ring k)
  double centre_stiffness = 0.4;  // N/mm, normal stiffness at the centre with the rim fixed
  int contact_nodes = 7;          // |c| of the local model, <= fem::LocalModel::kMaxNodes
};

class SyntheticMembrane {
 public:
  SyntheticMembrane(SyntheticMembraneConfig config, RimMotion rim);

  const Surface& rest_surface() const { return rest_; }
  const std::vector<int>& rim_vertices() const { return rim_; }
  bool is_free(int v) const { return free_index_[v] >= 0; }
  double tension() const { return tension_; }

  // Full solve at time t: rim displaced by the motion, nodal loads (N, per vertex; rim entries
  // ignored). u: per-vertex displacement, mm.
  void solve(double t, const std::vector<Eigen::Vector3d>& loads, std::vector<Eigen::Vector3d>& u) const;
  // The contact set for a point of the surface: the free corners of face f, then the free vertices
  // nearest the point, contact_nodes in all.
  std::vector<int> contact_set(const Eigen::Vector3d& point, int face) const;
  // Norton equivalent of the solved state (u, loads) on the free vertices c.
  void local_model(const std::vector<int>& c, const std::vector<Eigen::Vector3d>& u,
                   const std::vector<Eigen::Vector3d>& loads, fem::LocalModel& out) const;
  // Reference for the local model: a full solve with the vertices c prescribed to u_c (rim by the
  // motion, loads elsewhere as given); returns the forces the c vertices need, node-major.
  Eigen::VectorXd forces_with_prescribed(double t, const std::vector<Eigen::Vector3d>& loads,
                                         const std::vector<int>& c, const Eigen::VectorXd& u_c) const;

  // One refresh of a session: loads from the haptic feedback, full solve, local model at the
  // contact (or under the stylus), deformed surface. Returns the filled model (not yet prepared).
  void refresh(double t, const ContactFeedback& feedback, std::uint64_t sequence, ContactModel& out);
  std::string name() const {
    return "synthetic membrane (stand-in for fem: cotangent membrane, Roark-scaled)";
  }

 private:
  SyntheticMembraneConfig config_;
  RimMotion motion_;
  Surface rest_;
  std::vector<int> rim_;
  std::vector<int> free_index_;    // vertex -> index among free vertices, -1 on the rim
  std::vector<int> free_;          // free vertices
  Eigen::SparseMatrix<double> L_;  // scalar cotangent Laplacian times tension, #V by #V
  Eigen::SparseMatrix<double> L_ff_, L_fr_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  double tension_ = 1;
  std::vector<Eigen::Vector3d> loads_, u_, deformed_;
};

}  // namespace beatsim::haptic
