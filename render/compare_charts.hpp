// render/compare_charts.hpp
// The plots of `beatsim compare` (the FEM-versus-Roark study, apps/experiments/experiments.hpp): force versus
// deflection for each load eccentricity p (FEM with uniform pressure on the tip patch, FEM with
// a rigid flat tip, Roark's eq. 4.1) and the convergence of the FEM deflection error with the
// mesh (per element order, over the number of unknowns). The charts take plain values;
// read_compare_tables() fills them from the study's own CSV tables. Needs an X server (xvfb-run).
#pragma once

#include <filesystem>
#include <vector>

namespace beatsim::render {

// One configuration of the sweep (one row group of force_deflection.csv).
struct CompareCurve {
  double load_radius_mm = 0, thickness_mm = 0, tip_radius_mm = 0;
  std::vector<double> deflection_mm;
  std::vector<double> fem_pressure_N, fem_rigid_tip_N, roark_N;  // one per deflection
};

// One row of convergence.csv.
struct ConvergencePoint {
  int order = 0, refine = 0;
  double dofs = 0;
  double centre_error_percent = 0, profile_error_percent = 0;
};

struct CompareTables {
  std::vector<CompareCurve> curves;
  std::vector<ConvergencePoint> convergence;
};

// force_deflection.csv and convergence.csv of a compare output directory (the columns named in
// apps/experiments/experiments.hpp). Throws std::invalid_argument naming the file, the line or the column.
CompareTables read_compare_tables(const std::filesystem::path& dir);

// Writes into dir: force_deflection_p<P>_t<T>_r<R>.png per curve (three lines) and, when there is
// convergence data, convergence.png (centre and profile error in % over log10 of the unknowns,
// one colour per element order). Returns the files written. Throws std::invalid_argument for an
// empty or inconsistent curve.
std::vector<std::filesystem::path> write_compare_charts(const std::filesystem::path& dir,
                                                        const CompareTables& tables);

}  // namespace beatsim::render
