#include "fem/study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "fem/indenter.hpp"
#include "fem/roark.hpp"
#include "fem/surface.hpp"
#include "mesh/membrane.hpp"

namespace beatsim::fem {

StudyPoint indentation_study(mesh::Scene scene, double load_radius, double thickness, double tip_radius,
                             int profile_samples) {
  const auto t0 = std::chrono::steady_clock::now();
  scene.membrane.thickness = thickness;
  scene.mesh.indenter_radius = tip_radius;
  const mesh::TetMesh m = mesh::make_membrane_mesh(scene, {Eigen::Vector2d(load_radius, 0)});
  const Eigen::Vector2d centre(load_radius, 0);
  const IndenterStiffness k = indenter_stiffness(m, scene.material, centre, tip_radius);
  const Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius, thickness};

  StudyPoint out;
  out.load_radius = load_radius;
  out.thickness = thickness;
  out.tip_radius = tip_radius;
  out.order = m.order();
  out.nodes = m.node_count();
  out.dofs = 3 * m.node_count();
  out.tets = m.tet_count();
  out.k_pressure = k.pressure;
  out.k_rigid = k.rigid_tip;
  out.k_roark = 1.0 / roark_deflection_at_load(1.0, load_radius, plate);
  out.centre_error = (1.0 / k.pressure - 1.0 / out.k_roark) * out.k_roark;
  const double a = plate.radius;
  const double ymax = roark_deflection_at_load(1.0, load_radius, plate);
  for (int i = 0; i < profile_samples; ++i) {
    const double x = -a * 0.98 + 2 * a * 0.98 * i / std::max(profile_samples - 1, 1);
    ProfileSample s;
    s.x_mm = x;
    s.fem_mm_per_N = -displacement_at(m, k.u_pressure_unit, Eigen::Vector3d(x, 0, 0)).z();
    s.roark_mm_per_N = roark_deflection(1.0, centre, Eigen::Vector2d(x, 0), plate);
    out.profile.push_back(s);
    if (std::abs(x - load_radius) > 3 * thickness)
      out.profile_error = std::max(out.profile_error, std::abs(s.fem_mm_per_N - s.roark_mm_per_N) / ymax);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace beatsim::fem
