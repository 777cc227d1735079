// fem/indenter.hpp
// The paper's experiment 5.1 on the FEM, both ways of loading the clamped membrane:
//   rigid flat tip: the top nodes under a tip of radius r are pushed by delta along -z and held
//     there (bonded, no slip, no tilt); the output is the force the tip needs;
//   uniform pressure on the tip patch: a total force W spread over the patch faces; the output is
//     the top-face deflection under the load centre.
// The model is linear, so each is computed once for a unit input and scaled. Deflections and
// forces are positive along the load (-z), like fem/roark.hpp.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "fem/model.hpp"

namespace beatsim::fem {

struct IndenterStiffness {
  double rigid_tip = 0;             // N/mm: force per mm of tip travel (rigid flat tip)
  double pressure = 0;              // N/mm: total patch force per mm of deflection at the load centre
  double patch_area = 0;            // mm^2
  int tip_nodes = 0;                // top nodes under the rigid tip
  Eigen::VectorXd u_pressure_unit;  // 3N field under a unit (1 N) patch load, for profiles
};

// Clamps mesh set "clamp"; the tip patch is the top faces / top nodes within tip_radius of centre
// (with a small tolerance so polygon vertices on the circle belong to it). Factorises twice.
IndenterStiffness indenter_stiffness(const mesh::TetMesh& mesh, const mesh::Material& material,
                                     const Eigen::Vector2d& centre, double tip_radius);

}  // namespace beatsim::fem
