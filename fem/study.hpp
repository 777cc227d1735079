// fem/study.hpp
// The FEM-versus-Roark indentation study on the clamped membrane (paper section 5.1): for one
// load radius p and tip radius r, mesh the membrane with a tip circle at (p, 0), and measure
//  - the uniform-pressure stiffness of the tip patch (force per mm of top-face deflection under
//    the load centre) and the rigid flat tip's stiffness (force per mm of tip travel);
//  - their ratio to Roark's point-load stiffness (paper eq. 4.1);
//  - the deflection profile along the x axis against eq. 4.2, at points farther than 3 t from the
//    load, as an error relative to eq. 4.2's maximum (its value at the load point).
#pragma once

#include <vector>

#include "mesh/scene.hpp"

namespace beatsim::fem {

struct ProfileSample {
  double x_mm = 0;
  double fem_mm_per_N = 0;    // top-face deflection along the load for a 1 N patch load
  double roark_mm_per_N = 0;  // eq. 4.2, W = 1 N
};

struct StudyPoint {
  double load_radius = 0, thickness = 0, tip_radius = 0;  // mm
  int order = 2, nodes = 0, dofs = 0, tets = 0;
  double k_pressure = 0;     // N/mm, uniform pressure on the tip patch
  double k_rigid = 0;        // N/mm, rigid flat tip
  double k_roark = 0;        // N/mm, eq. 4.1
  double centre_error = 0;   // (1/k_pressure - 1/k_roark) / (1/k_roark): deflection error at the load
  double profile_error = 0;  // max |fem - roark| / roark max over samples farther than 3 t
  double seconds = 0;        // meshing + two factorisations + solves
  std::vector<ProfileSample> profile;
};

// scene: a membrane scene (its mesh settings are used as they are; thickness and tip radius are
// overridden by the arguments). Throws mesh::SceneError for a bad configuration.
StudyPoint indentation_study(mesh::Scene scene, double load_radius, double thickness, double tip_radius,
                             int profile_samples = 77);

}  // namespace beatsim::fem
