// apps/experiments.hpp
// The paper's experiments end to end (section 5), wired from the stages: the digital twin (or
// recorded frames) -> vision -> fem / prediction -> charts and tables. Each returns its metrics
// and a markdown section for the report; files go under options.out/<experiment>/.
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

// Progress lines on stderr, prefixed with the experiment's name.
void progress(const std::string& experiment, const std::string& text);

// Writes metrics as a nested JSON object ("a.b" -> {"a": {"b": v}}).
void write_metrics_json(const std::filesystem::path& file, const std::map<std::string, double>& metrics);

double rms(const std::vector<double>& v);

}  // namespace beatsim::app::experiments
