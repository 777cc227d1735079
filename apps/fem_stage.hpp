// apps/fem_stage.hpp
// Wires fem into a session as its model stage (haptic knows fem's LocalModel only, so the wiring
// lives here): the membrane's tet mesh, FemModel clamped at the side wall, the top face as the
// haptic surface, and per refresh: the clamp moved by the scripted boundary motion, the haptic
// contact force distributed over its face's nodes by the barycentric weights, one CHOLMOD solve,
// and fem::make_local_model for the contact nodes. Header-only so that tests can drive the very
// same stage.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "fem/condensation.hpp"
#include "fem/constraints.hpp"
#include "fem/model.hpp"
#include "haptic/model_stage.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "mesh/surface.hpp"

namespace beatsim::app {

class FemMembraneStage final : public haptic::ModelStage {
 public:
  FemMembraneStage(const mesh::Scene& scene, haptic::RimMotion rim, int contact_nodes = 6)
      : FemMembraneStage(mesh::make_mesh(scene), scene.material, std::move(rim), contact_nodes) {}

  FemMembraneStage(mesh::TetMesh tets, const mesh::Material& material, haptic::RimMotion rim,
                   int contact_nodes)
      : model_(tets, material, fem::Constraints().clamp(tets.set("clamp"))),
        rim_(std::move(rim)),
        contact_nodes_(contact_nodes) {
    if (contact_nodes < 1 || contact_nodes > fem::LocalModel::kMaxNodes)
      throw std::invalid_argument("session: contact nodes must lie in [1, 12]");
    const mesh::TetMesh& m = model_.mesh();
    // The top face, split through the mid-edge nodes of quadratic faces so every top node is a
    // surface vertex.
    const mesh::Surface boundary = mesh::boundary_surface(m, true);
    std::vector<char> top(static_cast<std::size_t>(m.node_count()), 0);
    for (int n : m.set("top")) top[n] = 1;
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
        on_top = on_top && top[node];
        f[k++] = node;
      }
      if (!on_top) continue;
      for (int a = 0; a < 3; ++a) {
        int& v = vertex_of[f[a]];
        if (v < 0) {
          v = static_cast<int>(P.size());
          P.push_back(m.nodes.row(f[a]).transpose());
          ids.push_back(f[a]);
        }
        f[a] = v;
      }
      F.push_back(f);
    }
    surface_ = haptic::make_surface(P, F, ids);
    const auto& con = model_.constrained_nodes();
    u_con_.resize(3 * static_cast<Eigen::Index>(con.size()));
    loads_ = Eigen::VectorXd::Zero(model_.dof_count());
    state_ = model_.make_state();
  }

  void refresh(double t, const haptic::ContactFeedback& fb, std::uint64_t sequence,
               haptic::ContactModel& out) override {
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
    if (out.surface.positions.size() != surface_.positions.size()) out.surface = surface_;
    positions_.resize(surface_.positions.size());
    for (int v = 0; v < surface_.vertex_count(); ++v) positions_[v] = deformed(v);
    haptic::set_positions(out.surface, positions_);
    if (face < 0) face = haptic::closest_point(out.surface, point, 1e9).triangle;
    contact_ = contact_set(point, face);
    out.local = fem::make_local_model(model_, state_, contact_, loads_, t);
    out.local.sequence = sequence;
    out.time = t;
  }

  std::string name() const override {
    return "fem (FemModel, " + std::to_string(model_.mesh().node_count()) + " nodes, order " +
           std::to_string(model_.mesh().order()) + ", clamp moved by the scripted beat)";
  }

  const fem::FemModel& model() const { return model_; }
  const fem::FemState& state() const { return state_; }
  const haptic::Surface& surface() const { return surface_; }
  const Eigen::VectorXd& loads() const { return loads_; }
  const Eigen::VectorXd& clamp_values() const { return u_con_; }
  const std::vector<int>& contact() const { return contact_; }

 private:
  Eigen::Vector3d deformed(int v) const {
    const int node = surface_.node_ids[v];
    if (state_.u.size() == 0) return surface_.positions[v];
    return surface_.positions[v] + state_.u.segment<3>(3 * node);
  }
  // The free corners of the contact face, then the free surface vertices nearest the point.
  std::vector<int> contact_set(const Eigen::Vector3d& point, int face) const {
    std::vector<int> c;
    if (face >= 0)
      for (int a = 0; a < 3; ++a) {
        const int node = surface_.node_ids[surface_.triangles[face][a]];
        if (model_.constrained_index(node) < 0) c.push_back(node);
      }
    std::vector<std::pair<double, int>> near;
    for (int v = 0; v < surface_.vertex_count(); ++v) {
      const int node = surface_.node_ids[v];
      if (model_.constrained_index(node) >= 0) continue;
      near.emplace_back((positions_[v] - point).squaredNorm(), node);
    }
    const auto want = static_cast<std::size_t>(contact_nodes_);
    std::partial_sort(near.begin(),
                      near.begin() + static_cast<std::ptrdiff_t>(std::min(near.size(), want + 3)),
                      near.end());
    for (const auto& [d, node] : near) {
      if (c.size() >= want) break;
      if (std::find(c.begin(), c.end(), node) == c.end()) c.push_back(node);
    }
    return c;
  }

  fem::FemModel model_;
  haptic::RimMotion rim_;
  int contact_nodes_;
  haptic::Surface surface_;
  Eigen::VectorXd u_con_, loads_;
  fem::FemState state_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<int> contact_;
};

}  // namespace beatsim::app
