// apps/session/fem_stage.hpp
// Wires fem into a session as its model stage (haptic knows fem's LocalModel only, so the wiring
// lives here). Two stages share the top face as the haptic surface and the contact-node choice:
// - FemMembraneStage (scripted motion): FemModel clamped at the side wall; per refresh the clamp is
//   moved by the scripted boundary motion, the haptic contact force is distributed over its face's
//   nodes by the barycentric weights, one CHOLMOD solve.
// - FemVisionStage (vision): fem::VisionDrivenSolver with the tracked nodes as Dirichlet conditions
//   (their measured displacements, superposition) and the base/clamp held; flagged frames keep the
//   last good model.
// Then the Norton-equivalent LocalModel of the contact nodes, the paper's 47 nodes for its collision
// test, and (when set_roark gave a plate) the Roark oracle's compliance for ForceSource::roark. Its stiffness
// K*_cc depends only on the contact set (linear model, fixed constraints), so fem::ContactCondenser caches it
// per set and a refresh only fills u_c0 and f_c0. Header-only so that tests can drive the very same stages.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/session/model_stage.hpp"
#include "fem/condensation.hpp"
#include "fem/constraints.hpp"
#include "fem/contact_condenser.hpp"
#include "fem/model.hpp"
#include "fem/roark.hpp"
#include "fem/vision_driven.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "mesh/surface.hpp"

namespace beatsim::session {

// The top face of a tet mesh (node set "top"), split through the mid-edge nodes of quadratic
// faces so every top node is a surface vertex, as the haptic surface.
inline haptic::Surface top_surface(const mesh::TetMesh& m, const std::string& set = "top") {
  const mesh::Surface boundary = mesh::boundary_surface(m, true);
  std::vector<char> top(static_cast<std::size_t>(m.node_count()), 0);
  for (int n : m.set(set)) top[static_cast<std::size_t>(n)] = 1;
  std::vector<int> vertex_of(static_cast<std::size_t>(m.node_count()), -1);
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> F;
  std::vector<int> ids;
  for (auto fh : boundary.mesh.faces()) {
    Eigen::Vector3i f;
    int k = 0;
    bool on_top = true;
    for (auto vh : boundary.mesh.fv_range(fh)) {
      const int node = boundary.node_ids[static_cast<std::size_t>(vh.idx())];
      on_top = on_top && top[static_cast<std::size_t>(node)];
      f[k++] = node;
    }
    if (!on_top) continue;
    for (int a = 0; a < 3; ++a) {
      int& v = vertex_of[static_cast<std::size_t>(f[a])];
      if (v < 0) {
        v = static_cast<int>(P.size());
        P.push_back(m.nodes.row(f[a]).transpose());
        ids.push_back(f[a]);
      }
      f[a] = v;
    }
    F.push_back(f);
  }
  if (F.empty())
    throw std::invalid_argument("session: the mesh has no '" + set + "' face for the haptic surface");
  return haptic::make_surface(P, F, ids);
}

// The plate the Roark oracle (paper eq. 4.1) sees, centred on the scene's origin: the membrane, or
// for the heart patch a clamped disc of its half-width and thickness, a stand-in (the patch is no
// plate: Roark there is a reference scale, not a model of it).
struct RoarkPlate {
  fem::Plate plate;
  std::string label;  // what the user feels, for the HUD and the summary
};
inline RoarkPlate roark_plate_of(const mesh::Scene& s) {
  if (s.kind == mesh::SceneKind::membrane)
    return {{s.material.E, s.material.nu, s.membrane.radius, s.membrane.thickness},
            "Roark eq. 4.1, membrane plate"};
  return {{s.material.E, s.material.nu, std::min(s.heart.length, s.heart.width) / 2, s.heart.thickness},
          "Roark eq. 4.1, clamped-disc stand-in for the heart patch"};
}

// Eq. 4.1 is linear in W for a fixed load point: y/W (mm/N) at the in-plane radius of point, held
// inside 0.95 a (at and beyond the rim the plate is rigid, y/W -> 0).
inline double roark_compliance_at(const fem::Plate& plate, const Eigen::Vector3d& point) {
  const double p = std::min(point.head<2>().norm(), 0.95 * plate.radius);
  return fem::roark_deflection_at_load(1.0, p, plate);
}

// The paper's collision nodes on the haptic surface: the dots and rim nodes of the membrane (31 +
// 16), the tracked points of the heart patch.
inline std::vector<int> paper_vertices(const mesh::TetMesh& m, const haptic::Surface& surface) {
  std::vector<int> vertex_of(static_cast<std::size_t>(m.node_count()), -1);
  for (int v = 0; v < surface.vertex_count(); ++v)
    vertex_of[static_cast<std::size_t>(surface.node_ids[static_cast<std::size_t>(v)])] = v;
  std::vector<int> out;
  const std::vector<std::string> sets = m.node_sets.count("dots") ? std::vector<std::string>{"dots", "rim"}
                                                                  : std::vector<std::string>{"tracked"};
  for (const std::string& set : sets)
    if (m.node_sets.count(set))
      for (int node : m.node_sets.at(set))
        if (vertex_of[static_cast<std::size_t>(node)] >= 0)
          out.push_back(vertex_of[static_cast<std::size_t>(node)]);
  return out;
}

// The paper's nodes and the Roark compliances of one refresh (point: the contact point).
inline void fill_paper_and_roark(const std::vector<int>& paper_vertex, const std::optional<RoarkPlate>& roark,
                                 const Eigen::Vector3d& point, haptic::ContactModel& out) {
  out.paper_vertex = paper_vertex;
  out.roark_valid = roark.has_value();
  if (!roark) return;
  out.roark_compliance = roark_compliance_at(roark->plate, point);
  out.paper_roark_compliance.resize(paper_vertex.size());
  for (std::size_t i = 0; i < paper_vertex.size(); ++i)
    out.paper_roark_compliance[i] =
        roark_compliance_at(roark->plate, out.surface.positions[static_cast<std::size_t>(paper_vertex[i])]);
}

// The contact nodes: the free corners of the contact face, then the free surface vertices nearest
// the point (positions: the deformed surface).
inline std::vector<int> choose_contact_nodes(const fem::FemModel& model, const haptic::Surface& surface,
                                             const std::vector<Eigen::Vector3d>& positions,
                                             const Eigen::Vector3d& point, int face, int count) {
  std::vector<int> c;
  if (face >= 0)
    for (int a = 0; a < 3; ++a) {
      const int node =
          surface.node_ids[static_cast<std::size_t>(surface.triangles[static_cast<std::size_t>(face)][a])];
      if (model.constrained_index(node) < 0) c.push_back(node);
    }
  std::vector<std::pair<double, int>> near;
  for (int v = 0; v < surface.vertex_count(); ++v) {
    const int node = surface.node_ids[static_cast<std::size_t>(v)];
    if (model.constrained_index(node) >= 0) continue;
    near.emplace_back((positions[static_cast<std::size_t>(v)] - point).squaredNorm(), node);
  }
  const auto want = static_cast<std::size_t>(count);
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(std::min(near.size(), want + 3)),
                    near.end());
  for (const auto& [d, node] : near) {
    if (c.size() >= want) break;
    if (std::find(c.begin(), c.end(), node) == c.end()) c.push_back(node);
  }
  return c;
}

class FemMembraneStage final : public ModelStage {
 public:
  FemMembraneStage(const mesh::Scene& scene, haptic::RimMotion rim, int contact_nodes = 6)
      : FemMembraneStage(mesh::make_mesh(scene), scene.material, std::move(rim), contact_nodes) {}

  FemMembraneStage(mesh::TetMesh tets, const mesh::Material& material, haptic::RimMotion rim,
                   int contact_nodes)
      : model_(tets, material, fem::Constraints().clamp(tets.set("clamp"))),
        rim_(std::move(rim)),
        contact_nodes_(contact_nodes),
        condenser_(model_) {
    if (contact_nodes < 1 || contact_nodes > fem::LocalModel::kMaxNodes)
      throw std::invalid_argument("session: contact nodes must lie in [1, 12]");
    surface_ = top_surface(model_.mesh());
    paper_vertex_ = paper_vertices(model_.mesh(), surface_);
    const auto& con = model_.constrained_nodes();
    u_con_.resize(3 * static_cast<Eigen::Index>(con.size()));
    loads_ = Eigen::VectorXd::Zero(model_.dof_count());
    state_ = model_.make_state();
  }

  bool update(const TrackedFrame& frame, const haptic::ContactFeedback& fb, std::uint64_t sequence,
              haptic::ContactModel& out) override {
    refresh(frame.time, fb, sequence, out);
    return true;
  }
  // The refresh at session time t: the clamp moved by the scripted motion.
  void refresh(double t, const haptic::ContactFeedback& fb, std::uint64_t sequence,
               haptic::ContactModel& out) {
    const auto& con = model_.constrained_nodes();
    const mesh::TetMesh& m = model_.mesh();
    for (std::size_t k = 0; k < con.size(); ++k)
      u_con_.segment<3>(3 * static_cast<Eigen::Index>(k)) = rim_(m.nodes.row(con[k]).transpose(), t);
    loads_.setZero();
    const bool touching = fb.contact && fb.triangle >= 0 && fb.triangle < surface_.triangle_count() &&
                          fb.force_on_tissue.allFinite() && fb.bary.allFinite();
    Eigen::Vector3d point = fb.stylus.allFinite() ? fb.stylus : Eigen::Vector3d::Zero();
    int face = -1;
    if (touching) {
      face = fb.triangle;
      point.setZero();
      for (int a = 0; a < 3; ++a) {
        const int v = surface_.triangles[face][a];
        point += fb.bary[a] * deformed(v);
        const int node = surface_.node_ids[v];
        if (model_.constrained_index(node) < 0) loads_.segment<3>(3 * node) = fb.bary[a] * fb.force_on_tissue;
      }
    }
    model_.solve(u_con_, loads_, state_);
    if (on_state_) on_state_(t, state_);
    if (out.surface.positions.size() != surface_.positions.size()) out.surface = surface_;
    positions_.resize(surface_.positions.size());
    for (int v = 0; v < surface_.vertex_count(); ++v) positions_[v] = deformed(v);
    haptic::set_positions(out.surface, positions_);
    if (face < 0) face = haptic::closest_point(out.surface, point, 1e9).triangle;
    contact_ = choose_contact_nodes(model_, surface_, positions_, point, face, contact_nodes_);
    out.local = condenser_.local_model(state_, contact_, loads_, t);
    out.local.sequence = sequence;
    out.time = t;
    fill_paper_and_roark(paper_vertex_, roark_, point, out);
  }
  // ForceSource::roark becomes available with this plate.
  void set_roark(RoarkPlate plate) { roark_ = std::move(plate); }

  std::string name() const override {
    return "fem (FemModel, " + std::to_string(model_.mesh().node_count()) + " nodes, order " +
           std::to_string(model_.mesh().order()) + ", clamp moved by the scripted beat)";
  }

  // Recording hook (e.g. render::VolumeRecorder::offer): called in the model thread after each
  // good solve with the session time and the full state; it must not block.
  using StateHook = std::function<void(double t, const fem::FemState& state)>;
  void on_state(StateHook hook) { on_state_ = std::move(hook); }

  const fem::FemModel& model() const { return model_; }
  const fem::FemState& state() const { return state_; }
  const haptic::Surface& surface() const { return surface_; }
  const Eigen::VectorXd& loads() const { return loads_; }
  const Eigen::VectorXd& clamp_values() const { return u_con_; }
  const std::vector<int>& contact() const { return contact_; }
  const fem::ContactCondenser& condenser() const { return condenser_; }

 private:
  Eigen::Vector3d deformed(int v) const {
    const int node = surface_.node_ids[v];
    if (state_.u.size() == 0) return surface_.positions[v];
    return surface_.positions[v] + state_.u.segment<3>(3 * node);
  }
  fem::FemModel model_;
  haptic::RimMotion rim_;
  int contact_nodes_;
  haptic::Surface surface_;
  Eigen::VectorXd u_con_, loads_;
  fem::FemState state_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<int> contact_;
  fem::ContactCondenser condenser_;
  StateHook on_state_;
  std::vector<int> paper_vertex_;
  std::optional<RoarkPlate> roark_;
};

// The vision-driven stage: each tracked frame's measured displacements (point - its position in
// the first frame) are Dirichlet conditions on the tracked nodes, `held` is clamped, one
// superposition solve gives the field, and the local model of the contact nodes is built on that
// state. The stylus load is not fed back here: the tracked shape is measured, and the renderer
// adds the stylus's own indentation through the local compliance (f_c0 = 0).
class FemVisionStage final : public ModelStage {
 public:
  FemVisionStage(const mesh::TetMesh& tets, const mesh::Material& material, const std::vector<int>& held,
                 std::vector<int> tracked, int contact_nodes, std::string what,
                 const std::string& surface_set = "top")
      : driven_(tets, material, held, tracked, exact_options()),
        tracked_(std::move(tracked)),
        contact_nodes_(contact_nodes),
        what_(std::move(what)),
        condenser_(driven_.model()) {
    if (contact_nodes < 1 || contact_nodes > fem::LocalModel::kMaxNodes)
      throw std::invalid_argument("session: contact nodes must lie in [1, 12]");
    surface_ = top_surface(driven_.model().mesh(), surface_set);
    paper_vertex_ = paper_vertices(driven_.model().mesh(), surface_);
    d_.resize(static_cast<Eigen::Index>(tracked_.size()), 3);
  }

  bool update(const TrackedFrame& frame, const haptic::ContactFeedback& fb, std::uint64_t sequence,
              haptic::ContactModel& out) override {
    if (frame.points.size() != tracked_.size() || frame.point_valid.size() != tracked_.size())
      throw std::runtime_error("session: a tracked frame has " + std::to_string(frame.points.size()) +
                               " points, the FEM tracks " + std::to_string(tracked_.size()) + " nodes");
    const mesh::TetMesh& m = driven_.model().mesh();
    if (rest_.empty()) {  // the first frame is the reference shape (as in the experiments)
      rest_.resize(tracked_.size());
      for (std::size_t k = 0; k < tracked_.size(); ++k)
        rest_[k] =
            frame.point_valid[k] ? frame.points[k] : Eigen::Vector3d(m.nodes.row(tracked_[k]).transpose());
    }
    for (std::size_t k = 0; k < tracked_.size(); ++k)
      d_.row(static_cast<Eigen::Index>(k)) = (frame.points[k] - rest_[k]).transpose();
    const fem::VisionFrame& vf = driven_.frame(d_, frame.point_valid);
    if (!vf.ok) {
      ++flagged_;
      return false;
    }
    const fem::FemState& st = driven_.state();
    if (on_state_) on_state_(frame.time, st);
    positions_.resize(surface_.positions.size());
    for (int v = 0; v < surface_.vertex_count(); ++v)
      positions_[static_cast<std::size_t>(v)] =
          surface_.positions[static_cast<std::size_t>(v)] +
          st.u.segment<3>(3 * surface_.node_ids[static_cast<std::size_t>(v)]);
    if (out.surface.positions.size() != surface_.positions.size()) out.surface = surface_;
    haptic::set_positions(out.surface, positions_);
    const bool touching =
        fb.contact && fb.triangle >= 0 && fb.triangle < surface_.triangle_count() && fb.bary.allFinite();
    Eigen::Vector3d point = fb.stylus.allFinite() ? fb.stylus : Eigen::Vector3d::Zero();
    int face = touching ? fb.triangle : -1;
    if (touching) {
      point.setZero();
      for (int a = 0; a < 3; ++a)
        point += fb.bary[a] *
                 positions_[static_cast<std::size_t>(surface_.triangles[static_cast<std::size_t>(face)][a])];
    } else {
      face = haptic::closest_point(out.surface, point, 1e9).triangle;
    }
    contact_ = choose_contact_nodes(driven_.model(), surface_, positions_, point, face, contact_nodes_);
    out.local = condenser_.local_model(st, contact_, Eigen::VectorXd(), frame.time);
    out.local.sequence = sequence;
    out.time = frame.time;
    fill_paper_and_roark(paper_vertex_, roark_, point, out);
    return true;
  }
  // ForceSource::roark becomes available with this plate.
  void set_roark(RoarkPlate plate) { roark_ = std::move(plate); }

  std::string name() const override {
    const mesh::TetMesh& m = driven_.model().mesh();
    return "fem driven by vision (" + what_ + "; " + std::to_string(m.node_count()) + " nodes, order " +
           std::to_string(m.order()) + ", " + std::to_string(tracked_.size()) +
           " tracked nodes as Dirichlet " +
           (driven_.uses_superposition() ? "by superposition" : "by sparse solve") + ")";
  }
  // Recording hook (e.g. render::VolumeRecorder::offer): called in the model thread after each
  // good solve with the session time and the full state; it must not block.
  using StateHook = std::function<void(double t, const fem::FemState& state)>;
  void on_state(StateHook hook) { on_state_ = std::move(hook); }

  const fem::VisionDrivenSolver& solver() const { return driven_; }
  const haptic::Surface& surface() const { return surface_; }
  const std::vector<int>& contact() const { return contact_; }
  const std::vector<int>& tracked() const { return tracked_; }
  const fem::ContactCondenser& condenser() const { return condenser_; }
  std::uint64_t flagged() const { return flagged_; }

 private:
  // Double-precision unit responses: the local model must match a full re-solve to 1e-6.
  static fem::VisionDrivenOptions exact_options() {
    fem::VisionDrivenOptions o;
    o.single_precision = false;
    return o;
  }
  fem::VisionDrivenSolver driven_;
  std::vector<int> tracked_;
  int contact_nodes_;
  std::string what_;
  haptic::Surface surface_;
  std::vector<Eigen::Vector3d> rest_, positions_;
  Eigen::MatrixX3d d_;
  std::vector<int> contact_;
  fem::ContactCondenser condenser_;
  std::uint64_t flagged_ = 0;
  StateHook on_state_;
  std::vector<int> paper_vertex_;
  std::optional<RoarkPlate> roark_;
};

}  // namespace beatsim::session
