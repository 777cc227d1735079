// apps/experiments/experiments.hpp
// beatsim::experiments: the paper's experiments end to end (section 5), wired from the stages: the
// digital twin (or recorded frames) -> vision -> fem / prediction -> charts and tables. Each is
// set-up -> run -> report, with the files written at the edge: it returns its metrics and a
// markdown section, and writes under options.out/<experiment>/. Also the main job (`beatsim run`)
// and the FEM-versus-Roark comparison (`beatsim compare`, the numerical study is fem/study.hpp).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace beatsim::app::experiments {

struct Options {
  std::filesystem::path out = "out";
  std::string scene;                   // empty: the experiment's built-in scene
  std::vector<std::string> overrides;  // --set key=value for that scene
  bool quick = false;                  // shortened run (integration tests): fewer steps and frames
  int supersample = 2;                 // twin anti-aliasing, samples per pixel side
  unsigned seed = 1;
  bool charts = true;                // PNG charts (need VTK and an X server)
  std::string motion = "synthetic";  // beating: synthetic | uestc-invivo | uestc-phantom | FILE.csv
  // Recorded frames in place of the twin (see README, "Real data").
  std::string left, right, rig, sensor_csv, robot_csv;
  std::string stereo_video;  // side-by-side stereo video (left half | right half) in place of --left/--right
  std::string seed_px;       // trajectory/beating on recorded frames: "U,V", a pixel of the first left image
  double fps = 30;           // frame rate of recorded frames (s between frames for prediction)
};

struct Result {
  std::map<std::string, double> metrics;  // "indentation.center_disp_rms_mm" -> value
  std::string report;                     // markdown section
  std::vector<std::filesystem::path> files;
};

Result indentation(const Options& options);
Result trajectory(const Options& options);
Result beating(const Options& options);

// The main job: the three experiments above, then DIR/metrics.json (with run.seconds) and
// DIR/report.md (the floors met or not, then each experiment's section). Returns the metrics.
std::map<std::string, double> main_job(const Options& options);

// `beatsim compare`: the FEM-versus-Roark study over load radii, thicknesses and tip radii
// (fem/study.hpp), written as CSV tables (one header row, units in the column names) and a short
// summary.md:
//   force_deflection.csv  load_radius_mm, thickness_mm, tip_radius_mm, deflection_mm, force_fem_N,
//                         force_fem_rigid_tip_N, force_roark_N
//   stiffness.csv         per configuration: the three stiffnesses and their ratios
//   profiles.csv          top-face deflection along x per newton, FEM and eq. 4.2
//   convergence.csv       element order x refinement at p = 0: nodes, dofs, error, time
struct CompareOptions {
  std::string scene = "membrane";             // file or built-in name
  std::vector<std::string> overrides;         // --set key=value
  std::vector<double> load_radii{0, 10, 20};  // mm
  std::vector<double> thicknesses{1.6, 2.4};  // mm
  std::vector<double> tip_radii{1.5, 3.0};    // mm
  std::vector<double> deflections;            // mm; empty: 0:0.5:5 (the paper's sweep)
  std::vector<int> convergence_orders{1, 2};
  std::vector<int> convergence_refines{0, 1};
  bool quick = false;  // the scene's thickness and tip only, convergence at order 2, refine 0
  bool charts = true;  // PNG charts of the tables (need VTK and an X server)
};
// Progress on stderr. Throws mesh::SceneError or std::invalid_argument for a bad configuration,
// std::runtime_error when a file cannot be written. Returns the files written.
std::vector<std::filesystem::path> compare(const CompareOptions& options, const std::filesystem::path& dir);

// Progress lines on stderr, prefixed with the experiment's name.
void progress(const std::string& experiment, const std::string& text);

// Writes metrics as a nested JSON object ("a.b" -> {"a": {"b": v}}).
void write_metrics_json(const std::filesystem::path& file, const std::map<std::string, double>& metrics);

// Root mean square (0 over nothing: callers that publish it check for emptiness first).
double rms(const std::vector<double>& v);

}  // namespace beatsim::app::experiments
