// apps/reference/reference.cpp
#include "apps/reference/reference.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "apps/reference/deck.hpp"

namespace beatsim::reference {
namespace fs = std::filesystem;
namespace {

const DatBlock* find_block(const std::vector<DatBlock>& blocks, const std::string& quantity,
                           const std::string& set, double time) {
  for (const auto& b : blocks)
    if (b.quantity == quantity && b.set == set && std::abs(b.time - time) <= 1e-6 * std::max(1.0, time))
      return &b;
  return nullptr;
}

Eigen::Matrix2d rotation(double phi) {
  Eigen::Matrix2d r;
  r << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  return r;
}

// Reads one output time of the .dat: force (pushing, both halves), deflection, displacement.
LevelResult read_time(const ReferenceProblem& p, const HalfDiscMesh& m, const std::vector<DatBlock>& blocks,
                      double t, const std::string& source, Eigen::MatrixX3d& u) {
  const DatBlock* tip = find_block(blocks, "total force", kTipSet, t);
  const DatBlock* rim = find_block(blocks, "total force", kRimSet, t);
  const DatBlock* disp = find_block(blocks, "displacements", kAllSet, t);
  if (!tip || !rim || !disp || tip->rows.size() != 1 || rim->rows.size() != 1)
    throw CalculixError(source + ": no complete output at step time " + std::to_string(t));
  u = Eigen::MatrixX3d::Zero(m.nodes.rows(), 3);
  for (const auto& [id, v] : disp->rows) {
    if (id < 1 || id > m.nodes.rows())
      throw CalculixError(source + ": node " + std::to_string(id) + " not in the mesh");
    u.row(id - 1) << v[0], v[1], v[2];
  }
  LevelResult r;
  // The half model carries half the load; reactions are what the supports exert on the body.
  r.force_N = p.load == Load::rigid_tip ? -2 * tip->rows[0].second[2] : 2 * rim->rows[0].second[2];
  r.tip_deflection_mm = -u(m.load_node, 2);
  return r;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

}  // namespace

ReferenceProblem membrane_problem(const mesh::Scene& scene) {
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() + ": the reference solver needs a membrane scene");
  ReferenceProblem p;
  p.membrane = {scene.membrane.radius, scene.membrane.thickness, scene.material.E, scene.material.nu};
  p.tip_radius = scene.mesh.indenter_radius;
  return p;
}

std::string deck_text(const ReferenceProblem& problem) {
  return write_deck(problem, half_disc_mesh(problem));
}

ReferenceResult solve(const ReferenceProblem& p, const RunOptions& options) {
  auto mesh = std::make_shared<const HalfDiscMesh>(half_disc_mesh(p));
  const std::string deck = write_deck(p, *mesh);
  const std::vector<double> times = p.nonlinear ? output_times(p) : std::vector<double>{1.0};
  if (options.progress)
    options.progress("reference: " + describe(p) + "; " + std::to_string(mesh->nodes.rows()) + " nodes, " +
                     std::to_string(mesh->hexes.size() + mesh->wedges.size()) + " elements");
  const CalculixRun run = run_calculix(deck, times, options);
  const std::string source = (run.dir / "deck.dat").string();
  const auto blocks = parse_dat(run.dat, source);
  ReferenceResult result;
  result.problem = p;
  result.deck_hash = run.hash;
  result.mesh = mesh;
  const double top = p.levels.back();
  Eigen::MatrixX3d u_linear;
  LevelResult linear;
  if (!p.nonlinear) linear = read_time(p, *mesh, blocks, 1.0, source, u_linear);
  for (double level : p.levels) {
    LevelResult r;
    Eigen::MatrixX3d u = Eigen::MatrixX3d::Zero(mesh->nodes.rows(), 3);
    if (level > 0 && p.nonlinear) {
      r = read_time(p, *mesh, blocks, level / top, source, u);
    } else if (level > 0) {  // linear: the solve at the largest level, scaled
      const double s = level / top;
      r = {level, s * linear.force_N, s * linear.tip_deflection_mm};
      u = s * u_linear;
    }
    r.level = level;
    result.rows.push_back(r);
    result.displacement.push_back(std::move(u));
  }
  return result;
}

Eigen::Vector3d ReferenceResult::surface_displacement(std::size_t row, const Eigen::Vector2d& xy) const {
  if (!has_field() || row >= rows.size())
    throw std::out_of_range("reference: no displacement field for this row");
  const HalfDiscMesh& m = *mesh;
  if (xy.norm() > m.radius * (1 + 1e-12)) throw std::out_of_range("reference: point outside the disc");
  Eigen::Vector2d local = rotation(-m.phi) * xy;
  const bool mirrored = local.y() < 0;
  local.y() = std::abs(local.y());
  const Eigen::Vector2d g = m.grid_coordinates(local);
  const int ia = std::clamp(static_cast<int>(std::floor(g.x() / 2)), 0, m.angular - 1);
  const int jr = std::clamp(static_cast<int>(std::floor(g.y() / 2)), 0, m.core + m.radial - 1);
  const double xi = g.x() - (2 * ia + 1), eta = g.y() - (2 * jr + 1);
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (int a = -1; a <= 1; ++a) {
    for (int b = -1; b <= 1; ++b) {
      if (a == 0 && b == 0) continue;
      // 8-node serendipity shape functions (Zienkiewicz & Taylor, The Finite Element Method).
      const double N = (a != 0 && b != 0) ? 0.25 * (1 + xi * a) * (1 + eta * b) * (xi * a + eta * b - 1)
                       : a == 0           ? 0.5 * (1 - xi * xi) * (1 + eta * b)
                                          : 0.5 * (1 + xi * a) * (1 - eta * eta);
      const int id = m.at(2 * ia + 1 + a, 2 * jr + 1 + b, m.nk - 1);
      u += N * displacement[row].row(id).transpose();
    }
  }
  if (mirrored) u.y() = -u.y();
  const Eigen::Vector2d w = rotation(m.phi) * u.head<2>();
  return {w.x(), w.y(), u.z()};
}

fs::path shipped_dir() { return mesh::assets_dir() / "reference"; }

std::optional<ReferenceResult> shipped(const ReferenceProblem& problem, const fs::path& dir) {
  static std::mutex mutex;
  static std::map<fs::path, std::vector<ReferenceResult>> loaded;
  std::lock_guard lock(mutex);
  auto it = loaded.find(dir);
  if (it == loaded.end()) {
    std::vector<ReferenceResult> all;
    if (fs::is_directory(dir))
      for (const auto& entry : fs::directory_iterator(dir))
        if (const std::string name = entry.path().filename().string();
            entry.path().extension() == ".csv" && name.find("_dots.csv") == std::string::npos)
          all.push_back(read_csv(entry.path()));
    it = loaded.emplace(dir, std::move(all)).first;
  }
  for (int level = 4; level >= 1; --level) {  // the finest level shipped
    ReferenceProblem p = problem;
    p.mesh_level = level;
    const std::string hash = deck_hash(deck_text(p));
    for (const ReferenceResult& r : it->second) {
      if (r.deck_hash != hash || r.rows.size() != p.levels.size()) continue;
      ReferenceResult out = r;
      out.problem = p;
      return out;
    }
  }
  return std::nullopt;
}

void write_csv(const ReferenceResult& r, const fs::path& file) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(file.string() + ": cannot open for writing");
    out.precision(10);
    out << "# beatsim reference (CalculiX): " << describe(r.problem) << "\n# deck_hash=" << r.deck_hash
        << "\n# mesh_level=" << r.problem.mesh_level << "\n"
        << (r.problem.load == Load::rigid_tip ? "depth_mm" : "force_level_N")
        << ",force_N,tip_deflection_mm\n";
    for (const auto& row : r.rows)
      out << row.level << "," << row.force_N << "," << row.tip_deflection_mm << "\n";
    if (!out) throw std::runtime_error(file.string() + ": write failed");
  }
  fs::rename(tmp, file);
}

ReferenceResult read_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot open the reference CSV");
  ReferenceResult r;
  std::string line;
  int n = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = file.string() + ":" + std::to_string(n) + ": ";
    if (line.rfind("#", 0) == 0) {
      const auto at = line.find("deck_hash=");
      if (at != std::string::npos) r.deck_hash = trim(line.substr(at + 10));
      if (line.rfind("# mesh_level=", 0) == 0) r.problem.mesh_level = std::atoi(line.c_str() + 13);
      continue;
    }
    if (!header) {
      if (trim(line) != "depth_mm,force_N,tip_deflection_mm" &&
          trim(line) != "force_level_N,force_N,tip_deflection_mm")
        throw std::invalid_argument(where + "expected the header depth_mm,force_N,tip_deflection_mm");
      header = true;
      continue;
    }
    LevelResult row;
    char c1 = 0, c2 = 0;
    std::istringstream s(line);
    if (!(s >> row.level >> c1 >> row.force_N >> c2 >> row.tip_deflection_mm) || c1 != ',' || c2 != ',' ||
        !std::isfinite(row.force_N) || !std::isfinite(row.tip_deflection_mm))
      throw std::invalid_argument(where + "expected three finite numbers");
    r.rows.push_back(row);
  }
  if (r.deck_hash.empty()) throw std::invalid_argument(file.string() + ": no '# deck_hash=' line");
  if (r.rows.empty()) throw std::invalid_argument(file.string() + ": no rows");
  return r;
}

}  // namespace beatsim::reference
