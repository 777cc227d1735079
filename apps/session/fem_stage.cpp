#include "apps/session/fem_stage.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "fem/constraints.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/surface.hpp"

namespace beatsim::session {

haptic::Surface top_surface(const mesh::TetMesh& m, const std::string& set) {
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

RoarkPlate roark_plate_of(const mesh::Scene& s) {
  if (s.kind == mesh::SceneKind::membrane)
    return {{s.material.E, s.material.nu, s.membrane.radius, s.membrane.thickness},
            "Roark eq. 4.1, membrane plate"};
  return {{s.material.E, s.material.nu, std::min(s.heart.length, s.heart.width) / 2, s.heart.thickness},
          "Roark eq. 4.1, clamped-disc stand-in for the heart patch"};
}

double roark_compliance_at(const fem::Plate& plate, const Eigen::Vector3d& point) {
  const double p = std::min(point.head<2>().norm(), 0.95 * plate.radius);
  return fem::roark_deflection_at_load(1.0, p, plate);
}

std::vector<int> paper_vertices(const mesh::TetMesh& m, const haptic::Surface& surface) {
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

std::vector<int> choose_contact_nodes(const fem::FemModel& model, const haptic::Surface& surface,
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

void FemStage::init(const fem::FemModel& model, int contact_nodes, const std::string& surface_set) {
  if (contact_nodes < 1 || contact_nodes > fem::LocalModel::kMaxNodes)
    throw std::invalid_argument("session: contact nodes must lie in [1, 12]");
  model_ = &model;
  contact_nodes_ = contact_nodes;
  condenser_ = std::make_unique<fem::ContactCondenser>(model);
  surface_ = top_surface(model.mesh(), surface_set);
  paper_vertex_ = paper_vertices(model.mesh(), surface_);
}

void FemStage::deform(const fem::FemState& st, double t, haptic::ContactModel& out) {
  if (on_state_) on_state_(t, st);
  positions_.resize(surface_.positions.size());
  for (int v = 0; v < surface_.vertex_count(); ++v)
    positions_[static_cast<std::size_t>(v)] =
        surface_.positions[static_cast<std::size_t>(v)] +
        st.u.segment<3>(3 * surface_.node_ids[static_cast<std::size_t>(v)]);
  if (out.surface.positions.size() != surface_.positions.size()) out.surface = surface_;
  haptic::set_positions(out.surface, positions_);
}

void FemStage::localize(const fem::FemState& st, const Eigen::Vector3d& point, int face,
                        const Eigen::VectorXd& loads, double t, std::uint64_t sequence,
                        haptic::ContactModel& out) {
  if (face < 0) face = haptic::closest_point(out.surface, point, 1e9).triangle;
  contact_ = choose_contact_nodes(*model_, surface_, positions_, point, face, contact_nodes_);
  out.local = condenser_->local_model(st, contact_, loads, t);
  out.local.sequence = sequence;
  out.time = t;
  out.paper_vertex = paper_vertex_;
  out.roark_valid = roark_.has_value();
  if (!roark_) return;
  out.roark_compliance = roark_compliance_at(roark_->plate, point);
  out.paper_roark_compliance.resize(paper_vertex_.size());
  for (std::size_t i = 0; i < paper_vertex_.size(); ++i)
    out.paper_roark_compliance[i] =
        roark_compliance_at(roark_->plate, out.surface.positions[static_cast<std::size_t>(paper_vertex_[i])]);
}

FemMembraneStage::FemMembraneStage(const mesh::Scene& scene, haptic::RimMotion rim, int contact_nodes)
    : FemMembraneStage(mesh::make_mesh(scene), scene.material, std::move(rim), contact_nodes) {}

FemMembraneStage::FemMembraneStage(mesh::TetMesh tets, const mesh::Material& material, haptic::RimMotion rim,
                                   int contact_nodes)
    : fem_(tets, material, fem::Constraints().clamp(tets.set("clamp"))), rim_(std::move(rim)) {
  init(fem_, contact_nodes);
  const auto& con = fem_.constrained_nodes();
  u_con_.resize(3 * static_cast<Eigen::Index>(con.size()));
  loads_ = Eigen::VectorXd::Zero(fem_.dof_count());
  state_ = fem_.make_state();
}

bool FemMembraneStage::update(const TrackedFrame& frame, const haptic::ContactFeedback& fb,
                              std::uint64_t sequence, haptic::ContactModel& out) {
  refresh(frame.time, fb, sequence, out);
  return true;
}

void FemMembraneStage::refresh(double t, const haptic::ContactFeedback& fb, std::uint64_t sequence,
                               haptic::ContactModel& out) {
  const auto& con = fem_.constrained_nodes();
  const mesh::TetMesh& m = fem_.mesh();
  for (std::size_t k = 0; k < con.size(); ++k)
    u_con_.segment<3>(3 * static_cast<Eigen::Index>(k)) = rim_(m.nodes.row(con[k]).transpose(), t);
  loads_.setZero();
  const bool touching = fb.contact && fb.triangle >= 0 && fb.triangle < surface_.triangle_count() &&
                        fb.force_on_tissue.allFinite() && fb.bary.allFinite();
  Eigen::Vector3d point = fb.stylus.allFinite() ? fb.stylus : Eigen::Vector3d::Zero();
  int face = -1;
  if (touching) {  // the contact force on its face's nodes, at the previous solve's positions
    face = fb.triangle;
    point.setZero();
    for (int a = 0; a < 3; ++a) {
      const int v = surface_.triangles[face][a];
      point += fb.bary[a] * deformed(v);
      const int node = surface_.node_ids[v];
      if (fem_.constrained_index(node) < 0) loads_.segment<3>(3 * node) = fb.bary[a] * fb.force_on_tissue;
    }
  }
  fem_.solve(u_con_, loads_, state_);
  deform(state_, t, out);
  localize(state_, point, face, loads_, t, sequence, out);
}

std::string FemMembraneStage::name() const {
  return "fem (FemModel, " + std::to_string(fem_.mesh().node_count()) + " nodes, order " +
         std::to_string(fem_.mesh().order()) + ", clamp moved by the scripted beat)";
}

Eigen::Vector3d FemMembraneStage::deformed(int v) const {
  const int node = surface_.node_ids[v];
  if (state_.u.size() == 0) return surface_.positions[v];
  return surface_.positions[v] + state_.u.segment<3>(3 * node);
}

namespace {
// Double-precision unit responses: the local model must match a full re-solve to 1e-6.
fem::VisionDrivenOptions exact_options() {
  fem::VisionDrivenOptions o;
  o.single_precision = false;
  return o;
}
}  // namespace

FemVisionStage::FemVisionStage(const mesh::TetMesh& tets, const mesh::Material& material,
                               const std::vector<int>& held, std::vector<int> tracked, int contact_nodes,
                               std::string what, const std::string& surface_set)
    : driven_(tets, material, held, tracked, exact_options()),
      tracked_(std::move(tracked)),
      what_(std::move(what)) {
  init(driven_.model(), contact_nodes, surface_set);
  d_.resize(static_cast<Eigen::Index>(tracked_.size()), 3);
}

bool FemVisionStage::update(const TrackedFrame& frame, const haptic::ContactFeedback& fb,
                            std::uint64_t sequence, haptic::ContactModel& out) {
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
  deform(st, frame.time, out);
  const bool touching =
      fb.contact && fb.triangle >= 0 && fb.triangle < surface_.triangle_count() && fb.bary.allFinite();
  Eigen::Vector3d point = fb.stylus.allFinite() ? fb.stylus : Eigen::Vector3d::Zero();
  const int face = touching ? fb.triangle : -1;
  if (touching) {  // on the newly deformed surface
    point.setZero();
    for (int a = 0; a < 3; ++a)
      point += fb.bary[a] *
               positions()[static_cast<std::size_t>(surface_.triangles[static_cast<std::size_t>(face)][a])];
  }
  localize(st, point, face, Eigen::VectorXd(), frame.time, sequence, out);
  return true;
}

std::string FemVisionStage::name() const {
  const mesh::TetMesh& m = driven_.model().mesh();
  return "fem driven by vision (" + what_ + "; " + std::to_string(m.node_count()) + " nodes, order " +
         std::to_string(m.order()) + ", " + std::to_string(tracked_.size()) + " tracked nodes as Dirichlet " +
         (driven_.uses_superposition() ? "by superposition" : "by sparse solve") + ")";
}

}  // namespace beatsim::session
