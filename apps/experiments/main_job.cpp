// The main job (`beatsim run`): all three experiments on the built-in twin, DIR/report.md with
// figures and numbers, DIR/metrics.json, a .pvd series per experiment.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "apps/experiments/experiments.hpp"

namespace beatsim::app::experiments {
namespace {

struct Floor {
  const char* metric;
  double limit;
  bool below;  // true: metric <= limit passes
  const char* text;
};

// The floors of the main job, checked and printed in the report.
constexpr Floor kFloors[] = {
    {"indentation.center_disp_rms_mm", 0.05, true,
     "5.1 centre node displacement, vision vs robot, RMS <= 0.05 mm"},
    {"indentation.force_fem_rms_rel", 0.05, true,
     "5.1 FEM force from vision within 5 % RMS of the sensor (1-5 mm)"},
    {"trajectory.rms_mm", 0.3, true, "5.2 3-D tracking RMS <= 0.3 mm"},
    {"beating.rms_mm", 0.5, true, "beating: tracking RMS <= 0.5 mm"},
    {"beating.residual_ratio", 5.0, false, "beating: residual motion after prediction >= 5x smaller"},
};

void write_report(const Options& o, const std::map<std::string, double>& metrics, const std::string& sections,
                  double seconds) {
  std::ofstream md(o.out / "report.md");
  md << std::setprecision(4);
  md << "# beatsim: the paper's experiments on the digital twin\n\n"
     << "Stereo images rendered by the twin from a reference model independent of the estimators, tracked by "
        "the vision stage, turned into forces by the condensed FEM and by Roark's formula (the oracle). "
     << (o.quick ? "Shortened run (--quick). " : "") << "Run time " << seconds << " s.\n\n"
     << "| floor | measured | met |\n|---|---|---|\n";
  for (const Floor& f : kFloors) {
    const auto it = metrics.find(f.metric);
    const bool have = it != metrics.end() && std::isfinite(it->second);
    const bool met = have && (f.below ? it->second <= f.limit : it->second >= f.limit);
    md << "| " << f.text << " | " << (have ? std::to_string(it->second) : "n/a") << " | "
       << (met ? "yes" : "**no**") << " |\n";
  }
  md << "\n" << sections << "All numbers: `metrics.json`.\n";
}

}  // namespace

std::map<std::string, double> main_job(const Options& o) {
  const auto start = std::chrono::steady_clock::now();
  std::filesystem::create_directories(o.out);
  std::map<std::string, double> metrics;
  std::string sections;
  int k = 0;
  for (auto* experiment : {&indentation, &trajectory, &beating}) {
    const char* names[] = {"indentation (5.1)", "trajectory (5.2)", "beating heart"};
    std::cerr << "run: [" << k + 1 << "/3] " << names[k] << "\n";
    const Result r = (*experiment)(o);
    metrics.insert(r.metrics.begin(), r.metrics.end());
    sections += r.report;
    ++k;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  metrics["run.seconds"] = seconds;
  write_metrics_json(o.out / "metrics.json", metrics);
  write_report(o, metrics, sections, seconds);
  std::cout << "run: report " << (o.out / "report.md").string() << ", metrics "
            << (o.out / "metrics.json").string() << " (" << std::fixed << std::setprecision(1) << seconds
            << " s)\n";
  return metrics;
}

}  // namespace beatsim::app::experiments
