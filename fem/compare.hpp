// fem/compare.hpp
// `beatsim compare`: the FEM-versus-Roark study over load radii, thicknesses and tip radii
// (fem/study.hpp), written as CSV tables (one header row, units in the column names) and a short
// summary.md:
//   force_deflection.csv  the contract table (issue 3): load_radius_mm, thickness_mm, tip_radius_mm,
//                         deflection_mm, force_fem_N, force_fem_rigid_tip_N, force_roark_N
//   stiffness.csv         per configuration: the three stiffnesses and their ratios
//   profiles.csv          top-face deflection along x per newton, FEM and eq. 4.2
//   convergence.csv       element order x refinement at p = 0: nodes, dofs, error, time
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mesh/scene.hpp"

namespace beatsim::fem {

struct CompareOptions {
  std::vector<double> load_radii{0, 10, 20};  // mm
  std::vector<double> thicknesses{1.6, 2.4};  // mm
  std::vector<double> tip_radii{1.5, 3.0};    // mm
  std::vector<double> deflections;            // mm; empty: 0:0.5:5 (the paper's sweep)
  std::vector<int> convergence_orders{1, 2};
  std::vector<int> convergence_refines{0, 1};
};

// progress(done, total, what) is called before each configuration. Throws mesh::SceneError or
// std::invalid_argument for a bad configuration, std::runtime_error when a file cannot be written.
void run_compare(const mesh::Scene& scene, const CompareOptions& options, const std::filesystem::path& dir,
                 const std::function<void(int, int, const std::string&)>& progress = {});

}  // namespace beatsim::fem
