// apps/session/view_frame.hpp
// The wiring between a session snapshot (SessionSnapshot) and the viewer's plain values
// (render::Surface, positions, |u|, dots: the tracker's points when vision drives the session, else
// the dot nodes of the FEM surface, and the tool) for `beatsim view`. The tool is what the servo
// loop did at the snapshot's tick: its collision mode and force source (the `c` and `f` keys switch
// the loop, SessionRunner::set_collision / set_force_source) are named by loop_mode_text. update()
// can still overlay the paper's test and the Roark oracle for display (a comparison the loop does
// not run).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "apps/session/fem_stage.hpp"
#include "apps/session/runner.hpp"
#include "fem/roark.hpp"
#include "haptic/collision_paper.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"
#include "render/boundary_surface.hpp"
#include "render/viewer.hpp"

namespace beatsim::session {

// The plate the Roark oracle (paper eq. 4.1) sees: the membrane, or for the heart patch a clamped
// disc of its half-width and thickness.
fem::Plate plate_of(const mesh::Scene& s);

// What the user feels at the snapshot's tick: the loop's collision test and force law.
std::string loop_mode_text(const SessionSnapshot& s, const mesh::Scene& scene);

// Everything the viewer needs from one session snapshot, in the viewer's plain values, plus what
// the keys toggle. Allocates only in the constructor (the first snapshot sizes it).
struct ViewFrame {
  render::Surface rest;           // the FEM stage's top surface at rest (mesh node positions)
  std::vector<int> dot_vertex;    // surface vertex of each tracked dot node
  std::vector<int> paper_vertex;  // the paper's 47 nodes (31 dots + 16 rim) for its collision test
  Eigen::MatrixX3d positions, dots;
  Eigen::VectorXd magnitude;
  std::vector<std::uint8_t> valid;
  std::vector<Eigen::Vector3d> paper_nodes;
  fem::Plate plate;
  bool membrane = true;

  ViewFrame(const mesh::TetMesh& m, const SessionSnapshot& s, const mesh::Scene& scene);

  // Copies the snapshot in; returns the tool to draw. paper: the contact and proxy of the paper's
  // 3-node test on the 47 nodes instead of the servo loop's god object; roark: the force of the
  // oracle eq. 4.1 from the proxy depth instead of the FEM's.
  render::ToolState update(const SessionSnapshot& s, bool paper, bool roark);
};

}  // namespace beatsim::session
