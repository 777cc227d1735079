// apps/session/fem_stage.hpp
// fem as a session's model stage (haptic knows fem's LocalModel only, so the wiring lives here).
// Two stages share one tail in their base FemStage: the top face as the haptic surface, the
// contact-node choice, the Norton-equivalent LocalModel of the contact nodes, the paper's 47 nodes
// for its collision test, and (when set_roark gave a plate) the Roark oracle's compliance for
// ForceSource::roark. Its stiffness K*_cc depends only on the contact set (linear model, fixed
// constraints), so fem::ContactCondenser caches it per set and a refresh only fills u_c0 and f_c0.
// - FemMembraneStage (scripted motion): FemModel clamped at the side wall; per refresh the clamp is
//   moved by the scripted boundary motion, the haptic contact force is distributed over its face's
//   nodes by the barycentric weights, one CHOLMOD solve.
// - FemVisionStage (vision): fem::VisionDrivenSolver with the tracked nodes as Dirichlet conditions
//   (their measured displacements, superposition) and the base/clamp held; flagged frames keep the
//   last good model.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/session/model_stage.hpp"
#include "fem/contact_condenser.hpp"
#include "fem/model.hpp"
#include "fem/roark.hpp"
#include "fem/vision_driven.hpp"
#include "haptic/surface.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::session {

// The top face of a tet mesh (node set `set`), split through the mid-edge nodes of quadratic
// faces so every top node is a surface vertex, as the haptic surface.
haptic::Surface top_surface(const mesh::TetMesh& m, const std::string& set = "top");

// The plate the Roark oracle (paper eq. 4.1) sees, centred on the scene's origin: the membrane, or
// for the heart patch a clamped disc of its half-width and thickness, a stand-in (the patch is no
// plate: Roark there is a reference scale, not a model of it).
struct RoarkPlate {
  fem::Plate plate;
  std::string label;  // what the user feels, for the HUD and the summary
};
RoarkPlate roark_plate_of(const mesh::Scene& s);

// Eq. 4.1 is linear in W for a fixed load point: y/W (mm/N) at the in-plane radius of point, held
// inside 0.95 a (at and beyond the rim the plate is rigid, y/W -> 0).
double roark_compliance_at(const fem::Plate& plate, const Eigen::Vector3d& point);

// The paper's collision nodes on the haptic surface (vertex ids): the dots then the rim nodes of
// the membrane (31 + 16), the tracked points of the heart patch.
std::vector<int> paper_vertices(const mesh::TetMesh& m, const haptic::Surface& surface);

// The contact nodes (mesh node ids): the free corners of the contact face, then the free surface
// vertices nearest the point (positions: the deformed surface), count in all.
std::vector<int> choose_contact_nodes(const fem::FemModel& model, const haptic::Surface& surface,
                                      const std::vector<Eigen::Vector3d>& positions,
                                      const Eigen::Vector3d& point, int face, int count);

// What both FEM stages share: the haptic surface, the contact nodes, the local model and the
// paper/Roark figures of a solved state.
class FemStage : public ModelStage {
 public:
  // ForceSource::roark becomes available with this plate.
  void set_roark(RoarkPlate plate) { roark_ = std::move(plate); }
  // Recording hook (e.g. render::VolumeRecorder::offer): called in the model thread after each
  // good solve with the session time and the full state; it must not block.
  using StateHook = std::function<void(double t, const fem::FemState& state)>;
  void on_state(StateHook hook) { on_state_ = std::move(hook); }

  const fem::FemModel& model() const { return *model_; }
  const haptic::Surface& surface() const { return surface_; }
  const std::vector<int>& contact() const { return contact_; }
  const fem::ContactCondenser& condenser() const { return *condenser_; }

 protected:
  // model must outlive the stage (a member of the derived stage). Throws std::invalid_argument for
  // contact_nodes outside [1, 12] or a mesh without the surface set.
  void init(const fem::FemModel& model, int contact_nodes, const std::string& surface_set = "top");
  // The tail of a refresh after the solve, in two steps. deform: calls the state hook, puts the
  // deformed surface of state into out (positions() then holds it). localize: the contact nodes at
  // point (face < 0: the face under it), their local model with loads (empty: none), the paper's
  // nodes and the Roark compliances.
  void deform(const fem::FemState& state, double t, haptic::ContactModel& out);
  void localize(const fem::FemState& state, const Eigen::Vector3d& point, int face,
                const Eigen::VectorXd& loads, double t, std::uint64_t sequence, haptic::ContactModel& out);
  const std::vector<Eigen::Vector3d>& positions() const { return positions_; }

  haptic::Surface surface_;

 private:
  const fem::FemModel* model_ = nullptr;
  int contact_nodes_ = 6;
  std::unique_ptr<fem::ContactCondenser> condenser_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<int> contact_;
  std::vector<int> paper_vertex_;
  std::optional<RoarkPlate> roark_;
  StateHook on_state_;
};

class FemMembraneStage final : public FemStage {
 public:
  FemMembraneStage(const mesh::Scene& scene, haptic::RimMotion rim, int contact_nodes = 6);
  FemMembraneStage(mesh::TetMesh tets, const mesh::Material& material, haptic::RimMotion rim,
                   int contact_nodes);

  bool update(const TrackedFrame& frame, const haptic::ContactFeedback& fb, std::uint64_t sequence,
              haptic::ContactModel& out) override;
  // The refresh at session time t: the clamp moved by the scripted motion, the contact force on
  // its face's nodes, one solve.
  void refresh(double t, const haptic::ContactFeedback& fb, std::uint64_t sequence,
               haptic::ContactModel& out);
  std::string name() const override;

  const fem::FemState& state() const { return state_; }
  const Eigen::VectorXd& loads() const { return loads_; }
  const Eigen::VectorXd& clamp_values() const { return u_con_; }

 private:
  Eigen::Vector3d deformed(int v) const;
  fem::FemModel fem_;
  haptic::RimMotion rim_;
  Eigen::VectorXd u_con_, loads_;
  fem::FemState state_;
};

// The vision-driven stage: each tracked frame's measured displacements (point - its position in
// the first frame) are Dirichlet conditions on the tracked nodes, `held` is clamped, one
// superposition solve gives the field, and the local model of the contact nodes is built on that
// state. The stylus load is not fed back here: the tracked shape is measured, and the renderer
// adds the stylus's own indentation through the local compliance (f_c0 = 0).
class FemVisionStage final : public FemStage {
 public:
  FemVisionStage(const mesh::TetMesh& tets, const mesh::Material& material, const std::vector<int>& held,
                 std::vector<int> tracked, int contact_nodes, std::string what,
                 const std::string& surface_set = "top");

  bool update(const TrackedFrame& frame, const haptic::ContactFeedback& fb, std::uint64_t sequence,
              haptic::ContactModel& out) override;
  std::string name() const override;

  const fem::VisionDrivenSolver& solver() const { return driven_; }
  const std::vector<int>& tracked() const { return tracked_; }
  std::uint64_t flagged() const { return flagged_; }

 private:
  fem::VisionDrivenSolver driven_;
  std::vector<int> tracked_;
  std::string what_;
  std::vector<Eigen::Vector3d> rest_;
  Eigen::MatrixX3d d_;
  std::uint64_t flagged_ = 0;
};

}  // namespace beatsim::session
