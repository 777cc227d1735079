// apps/reference/problem.hpp
// A reference problem: the clamped membrane of the scene, loaded by a bonded rigid tip pushed
// normal to the rest plane (or by a uniform pressure on the tip's footprint), solved by an
// established external code (CalculiX) that shares no code or assumption with fem/.
// Units: mm, N, MPa (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace beatsim::reference {

// The disc: top face z = 0, bottom z = -thickness, centre at the origin, the cylindrical rim face
// clamped (every displacement component zero).
struct Membrane {
  double radius = 39.0;    // a, mm
  double thickness = 1.6;  // t, mm
  double E = 27.2;         // Young's modulus, MPa
  double nu = 0.45;        // Poisson's ratio
};

enum class Material {
  linear_elastic,  // Hooke's law (with NLGEOM: St Venant-Kirchhoff-like large-rotation elasticity)
  neo_hookean,     // compressible neo-Hooke from E, nu: C10 = mu/2, D1 = 2/K (needs nonlinear)
};

enum class Load {
  rigid_tip,       // levels are depths (mm): the footprint's top nodes move by (0, 0, -depth)
  pressure_patch,  // levels are total forces (N), a uniform pressure on the footprint
};

struct ReferenceProblem {
  Membrane membrane;
  Eigen::Vector2d load_point = Eigen::Vector2d::Zero();  // mm, world frame, on the top face
  double tip_radius = 1.5;                               // footprint radius, mm
  Load load = Load::rigid_tip;
  std::vector<double> levels;  // ascending, >= 0, the last > 0 (depth mm or force N, see Load)
  bool nonlinear = false;      // geometric nonlinearity (CalculiX NLGEOM), one run with continuation
  Material material = Material::linear_elastic;
  // 1 (coarse, the shipped NLGEOM level) .. 4 (fine); see mesh_size(). The linear centre force
  // at 5 mm changes by -0.87 %, -0.25 % and -0.11 % from level to level (assets/reference).
  int mesh_level = 1;
};

// Element counts of the structured half-disc mesh of a level.
struct MeshSize {
  int angular;       // elements over the half circle around the load point
  int radial;        // element rings from the footprint's edge to the rim
  int core;          // element rings inside the footprint (the innermost are wedges)
  int layers;        // elements through the thickness
  double edge;       // element size at the footprint's edge, mm (both sides)
  double top_layer;  // top layer's thickness as a fraction of t (layers thicken downwards)
};
MeshSize mesh_size(int level);

// Throws std::invalid_argument naming the field when the problem cannot be solved as posed
// (non-positive sizes, nu outside (0, 0.5), footprint not inside the disc, bad levels,
// neo-Hookean without nonlinear).
void validate(const ReferenceProblem& problem);

// One line describing the problem (for headers and progress).
std::string describe(const ReferenceProblem& problem);

const char* name(Material material);

}  // namespace beatsim::reference
