#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "apps/experiments/experiments.hpp"

namespace beatsim::app::experiments {

void progress(const std::string& experiment, const std::string& text) {
  std::cerr << experiment << ": " << text << std::endl;
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

void write_metrics_json(const std::filesystem::path& file, const std::map<std::string, double>& metrics) {
  std::map<std::string, std::map<std::string, double>> groups;
  for (const auto& [key, value] : metrics) {
    const auto dot = key.find('.');
    if (dot == std::string::npos) throw std::logic_error("metric without a group: " + key);
    groups[key.substr(0, dot)][key.substr(dot + 1)] = value;
  }
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  out.precision(10);
  out << "{\n";
  size_t g = 0;
  for (const auto& [group, values] : groups) {
    out << "  \"" << group << "\": {\n";
    size_t k = 0;
    for (const auto& [name, value] : values) {
      out << "    \"" << name << "\": ";
      if (std::isfinite(value))
        out << value;
      else
        out << "null";
      out << (++k < values.size() ? ",\n" : "\n");
    }
    out << "  }" << (++g < groups.size() ? ",\n" : "\n");
  }
  out << "}\n";
}

}  // namespace beatsim::app::experiments
