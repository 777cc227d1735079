// apps/reference/problem.cpp
#include "apps/reference/problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace beatsim::reference {

MeshSize mesh_size(int level) {
  switch (level) {
    // Uniform layers: the force converges slowest through the thickness (C3D20R, a/t = 24).
    case 1:
      return {12, 16, 3, 4, 0.3, 1.0 / 4};
    case 2:
      return {16, 24, 3, 6, 0.3, 1.0 / 6};
    case 3:
      return {20, 32, 4, 8, 0.2, 1.0 / 8};
    case 4:
      return {24, 40, 5, 10, 0.15, 1.0 / 10};
    default:
      throw std::invalid_argument("reference mesh level " + std::to_string(level) + ": expected 1 to 4");
  }
}

void validate(const ReferenceProblem& p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("reference problem: " + what); };
  const Membrane& m = p.membrane;
  if (!(m.radius > 0) || !(m.thickness > 0) || !(m.E > 0)) fail("radius, thickness and E must be positive");
  if (!(m.nu > 0 && m.nu < 0.5)) fail("nu = " + std::to_string(m.nu) + " must lie in (0, 0.5)");
  if (!(p.tip_radius > 0)) fail("tip radius must be positive");
  if (!std::isfinite(p.load_point.norm()) || p.load_point.norm() + p.tip_radius > m.radius - m.thickness)
    fail("the tip's footprint (centre " + std::to_string(p.load_point.x()) + ", " +
         std::to_string(p.load_point.y()) + " mm, radius " + std::to_string(p.tip_radius) +
         " mm) must lie at least one thickness inside the rim");
  if (p.levels.empty()) fail("no load levels");
  for (std::size_t i = 0; i < p.levels.size(); ++i) {
    if (!std::isfinite(p.levels[i]) || p.levels[i] < 0) fail("load levels must be finite and >= 0");
    if (i > 0 && !(p.levels[i] > p.levels[i - 1])) fail("load levels must increase strictly");
  }
  if (!(p.levels.back() > 0)) fail("the largest load level must be positive");
  if (p.material == Material::neo_hookean && !p.nonlinear)
    fail("the neo-Hookean material needs geometric nonlinearity (nonlinear)");
  mesh_size(p.mesh_level);
}

const char* name(Material material) { return material == Material::neo_hookean ? "neo-hookean" : "linear"; }

std::string describe(const ReferenceProblem& p) {
  std::ostringstream s;
  s << "membrane a=" << p.membrane.radius << " t=" << p.membrane.thickness << " E=" << p.membrane.E
    << " nu=" << p.membrane.nu << ", " << (p.load == Load::rigid_tip ? "bonded rigid tip" : "pressure patch")
    << " of radius " << p.tip_radius << " mm at (" << p.load_point.x() << ", " << p.load_point.y() << ") mm, "
    << (p.nonlinear ? "NLGEOM" : "linear") << ", material " << name(p.material) << ", mesh level "
    << p.mesh_level;
  return s.str();
}

}  // namespace beatsim::reference
