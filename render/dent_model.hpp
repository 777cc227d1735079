// render/dent_model.hpp
// A stand-in for the FEM stage so the viewer, the recorder and the benchmark run before branch
// fem is merged: the stylus pressing into the top surface makes a Gaussian dent,
//   u_z(v) = -d exp(-|x_v - x_c|^2 / (2 w^2)),   d = max(0, z_top(x_c) - z_stylus),
// with x_c the stylus' projection on the top surface (nearest top vertex). Geometry only: the
// force comes from elsewhere (the CLI uses the Roark oracle, fem/roark.hpp). Not physics.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "render/boundary_surface.hpp"

namespace beatsim::render {

struct Dent {
  double depth_mm = 0;                                // d (0: no contact)
  Eigen::Vector3d contact = Eigen::Vector3d::Zero();  // x_c on the rest surface (mm)
  bool contact_flag = false;
};

class DentModel {
 public:
  // top: surface vertex ids of the indentable face (e.g. those whose mesh node is in "top");
  // width_mm: w. Throws std::invalid_argument for an empty top or w <= 0.
  DentModel(const Surface& surface, std::vector<int> top, double width_mm);

  // Surface vertex ids of mesh node set `set_nodes` (e.g. mesh.node_sets.at("top")).
  static std::vector<int> vertices_of(const Surface& surface, const std::vector<int>& set_nodes);

  // Depth and contact point only (O(#top), no allocation): what a 1 kHz loop needs.
  Dent probe(const Eigen::Vector3d& stylus) const;
  // probe() and the dented positions (#V by 3) and |u| (#V) written into preallocated outputs.
  Dent apply(const Eigen::Vector3d& stylus, Eigen::MatrixX3d& positions, Eigen::VectorXd& magnitude) const;

  // The dent's displacement (mm, along z) at an arbitrary point x for a probed dent d.
  double depth_at(const Eigen::Vector3d& x, const Dent& d) const;

  const Surface& surface() const { return surface_; }

 private:
  Surface surface_;
  std::vector<int> top_;
  double width_;
};

// A scripted training motion for off-screen runs: the stylus comes down onto the centre, presses
// to max_depth_mm while circling (radius 8 mm), then lifts off. period_s: one full press.
// rest_top_z: height of the surface under the centre (mm). Returns the stylus tip at time t.
Eigen::Vector3d scripted_stylus(double t, double period_s, double rest_top_z, double max_depth_mm);

}  // namespace beatsim::render
