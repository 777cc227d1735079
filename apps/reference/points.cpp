// apps/reference/points.cpp
// Displacements of named top-face points (the fiducial dots), and their shipped CSV files.
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "apps/reference/reference.hpp"

namespace beatsim::reference {
namespace fs = std::filesystem;

PointDisplacements point_displacements(const ReferenceResult& r, const std::vector<Eigen::Vector2d>& points) {
  PointDisplacements out;
  out.deck_hash = r.deck_hash;
  out.points = points;
  for (std::size_t row = 0; row < r.rows.size(); ++row) {
    out.levels.push_back(r.rows[row].level);
    Eigen::MatrixX3d u(static_cast<Eigen::Index>(points.size()), 3);
    for (std::size_t k = 0; k < points.size(); ++k)
      u.row(static_cast<Eigen::Index>(k)) = r.surface_displacement(row, points[k]).transpose();
    out.displacement.push_back(std::move(u));
  }
  return out;
}

void write_points_csv(const PointDisplacements& p, const fs::path& file) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(file.string() + ": cannot open for writing");
    out.precision(10);
    out << "# beatsim reference (CalculiX): top-face displacements of the points\n# deck_hash=" << p.deck_hash
        << "\ndepth_mm,point,x_mm,y_mm,ux_mm,uy_mm,uz_mm\n";
    for (std::size_t row = 0; row < p.levels.size(); ++row)
      for (std::size_t k = 0; k < p.points.size(); ++k) {
        const auto u = p.displacement[row].row(static_cast<Eigen::Index>(k));
        out << p.levels[row] << "," << k << "," << p.points[k].x() << "," << p.points[k].y() << "," << u(0)
            << "," << u(1) << "," << u(2) << "\n";
      }
    if (!out) throw std::runtime_error(file.string() + ": write failed");
  }
  fs::rename(tmp, file);
}

PointDisplacements read_points_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot open the reference points CSV");
  PointDisplacements p;
  std::string line;
  int n = 0;
  std::vector<std::array<double, 7>> rows;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("#", 0) == 0) {
      if (const auto at = line.find("deck_hash="); at != std::string::npos)
        p.deck_hash = line.substr(at + 10);
      continue;
    }
    if (line.rfind("depth_mm,", 0) == 0) continue;
    std::array<double, 7> v{};
    std::stringstream s(line);
    std::string f;
    int k = 0;
    while (k < 7 && std::getline(s, f, ',')) {
      try {
        v[static_cast<std::size_t>(k++)] = std::stod(f);
      } catch (const std::exception&) {
        k = -1;
        break;
      }
    }
    if (k != 7 || !std::isfinite(v[6]))
      throw std::invalid_argument(file.string() + ":" + std::to_string(n) + ": expected 7 numbers");
    rows.push_back(v);
  }
  if (p.deck_hash.empty() || rows.empty())
    throw std::invalid_argument(file.string() + ": no '# deck_hash=' line or no rows");
  for (const auto& v : rows) {
    if (p.levels.empty() || v[0] != p.levels.back()) {
      p.levels.push_back(v[0]);
      p.displacement.emplace_back(0, 3);
    }
    if (p.levels.size() == 1) p.points.emplace_back(v[2], v[3]);
    auto& u = p.displacement.back();
    u.conservativeResize(u.rows() + 1, 3);
    u.row(u.rows() - 1) << v[4], v[5], v[6];
  }
  for (const auto& u : p.displacement)
    if (u.rows() != static_cast<Eigen::Index>(p.points.size()))
      throw std::invalid_argument(file.string() + ": every depth needs the same points");
  return p;
}

std::optional<PointDisplacements> shipped_points(const ReferenceProblem& problem, const fs::path& dir) {
  if (!fs::is_directory(dir)) return std::nullopt;
  for (int level = 4; level >= 1; --level) {  // the finest level shipped
    ReferenceProblem p = problem;
    p.mesh_level = level;
    const std::string hash = deck_hash(deck_text(p));
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.size() < 9 || name.substr(name.size() - 9) != "_dots.csv") continue;
      PointDisplacements d = read_points_csv(entry.path());
      if (d.deck_hash == hash && d.levels == p.levels) return d;
    }
  }
  return std::nullopt;
}

}  // namespace beatsim::reference
