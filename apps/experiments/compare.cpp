// `beatsim compare`: the FEM-versus-Roark study of fem/study.hpp over load radii, thicknesses and
// tip radii, written as CSV tables and summary.md (and the charts of render/compare_charts.hpp).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "apps/experiments/experiments.hpp"
#include "fem/roark.hpp"
#include "fem/study.hpp"
#include "mesh/scene.hpp"
#ifdef BEATSIM_WITH_VTK
#include "render/compare_charts.hpp"
#endif

namespace beatsim::app::experiments {
namespace {

using fem::StudyPoint;

std::ofstream open_csv(const std::filesystem::path& p, const std::string& header) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error(p.string() + ": cannot write");
  f << std::setprecision(10) << header << "\n";
  return f;
}

void report_progress(int done, int total, const std::string& what) {
  std::cerr << "compare: [" << done << "/" << total << "] " << what << "\n";
}

// The configurations of the sweep, measured, with their rows in force_deflection, stiffness and
// profiles.csv.
std::vector<StudyPoint> sweep_configurations(const mesh::Scene& scene, const CompareOptions& o,
                                             const std::vector<double>& sweep,
                                             const std::filesystem::path& dir, int& done, int total) {
  auto fd =
      open_csv(dir / "force_deflection.csv",
               "load_radius_mm,thickness_mm,tip_radius_mm,deflection_mm,force_fem_N,force_fem_rigid_tip_N,"
               "force_roark_N");
  auto st =
      open_csv(dir / "stiffness.csv",
               "load_radius_mm,thickness_mm,tip_radius_mm,nodes,k_pressure_N_per_mm,k_rigid_tip_N_per_mm,"
               "k_roark_N_per_mm,pressure_over_roark,rigid_tip_over_roark,rigid_tip_over_pressure,"
               "centre_deflection_error_percent,profile_error_percent");
  auto pr = open_csv(
      dir / "profiles.csv",
      "load_radius_mm,thickness_mm,tip_radius_mm,x_mm,deflection_fem_mm_per_N,deflection_roark_mm_per_N");
  std::vector<StudyPoint> points;
  for (double t : o.thicknesses)
    for (double r : o.tip_radii)
      for (double p : o.load_radii) {
        std::ostringstream what;
        what << "p = " << p << " mm, t = " << t << " mm, tip " << r << " mm";
        report_progress(done++, total, what.str());
        const StudyPoint s = fem::indentation_study(scene, p, t, r);
        points.push_back(s);
        const fem::Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius, t};
        for (double y : sweep)
          fd << p << "," << t << "," << r << "," << y << "," << s.k_pressure * y << "," << s.k_rigid * y
             << "," << fem::roark_force_from_deflection(y, p, plate) << "\n";
        st << p << "," << t << "," << r << "," << s.nodes << "," << s.k_pressure << "," << s.k_rigid << ","
           << s.k_roark << "," << s.k_pressure / s.k_roark << "," << s.k_rigid / s.k_roark << ","
           << s.k_rigid / s.k_pressure << "," << 100 * s.centre_error << "," << 100 * s.profile_error << "\n";
        for (const auto& q : s.profile)
          pr << p << "," << t << "," << r << "," << q.x_mm << "," << q.fem_mm_per_N << "," << q.roark_mm_per_N
             << "\n";
      }
  return points;
}

struct ConvergencePoint {
  StudyPoint s;
  int refine = 0;
};

// Element order x refinement at p = 0, with its rows in convergence.csv.
std::vector<ConvergencePoint> convergence(const mesh::Scene& scene, const CompareOptions& o,
                                          const std::filesystem::path& dir, int& done, int total) {
  auto cv = open_csv(dir / "convergence.csv",
                     "order,refine,edge_length_mm,nodes,dofs,tets,centre_deflection_error_percent,"
                     "profile_error_percent,seconds");
  std::vector<ConvergencePoint> conv;
  for (int order : o.convergence_orders)
    for (int refine : o.convergence_refines) {
      mesh::Scene sc = scene;
      sc.mesh.order = order;
      sc.mesh.refine = refine;
      report_progress(done++, total,
                      "convergence: order " + std::to_string(order) + ", refine " + std::to_string(refine));
      const StudyPoint s =
          fem::indentation_study(sc, 0, scene.membrane.thickness, scene.mesh.indenter_radius);
      conv.push_back({s, refine});
      cv << order << "," << refine << "," << scene.mesh.edge_length / std::pow(2.0, refine) << "," << s.nodes
         << "," << s.dofs << "," << s.tets << "," << 100 * s.centre_error << "," << 100 * s.profile_error
         << "," << s.seconds << "\n";
    }
  return conv;
}

// The configurations and the convergence table, and why FEM and Roark differ.
void write_tables(std::ostream& md, const mesh::Scene& scene, const std::vector<StudyPoint>& points,
                  const std::vector<ConvergencePoint>& conv) {
  md << "# FEM versus Roark (clamped membrane)\n\n"
     << "E = " << scene.material.E << " MPa, nu = " << scene.material.nu << ", a = " << scene.membrane.radius
     << " mm; mesh order " << scene.mesh.order << ", edge " << scene.mesh.edge_length << " mm / 2^"
     << scene.mesh.refine << ". Roark: thin (Kirchhoff) plate, point load (paper eqs. 4.1, 4.2).\n\n"
     << "| p (mm) | t (mm) | tip r (mm) | nodes | pressure/Roark | rigid tip/Roark | rigid/pressure | "
        "centre defl. error (%) | profile error (%) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : points)
    md << "| " << s.load_radius << " | " << s.thickness << " | " << s.tip_radius << " | " << s.nodes << " | "
       << s.k_pressure / s.k_roark << " | " << s.k_rigid / s.k_roark << " | " << s.k_rigid / s.k_pressure
       << " | " << 100 * s.centre_error << " | " << 100 * s.profile_error << " |\n";
  md << "\nStiffness ratios > 1: the FEM needs more force than Roark for the same deflection. The error "
        "columns "
        "compare the uniform-pressure FEM deflection with eq. 4.1 at the load centre and eq. 4.2 along x "
        "(farther than 3 t from the load, relative to eq. 4.2's maximum).\n\n"
     << "Why they differ: (1) a rigid flat tip holds a whole patch at the same deflection and, bonded, "
        "cannot tilt, so it also resists the plate's rotation under the load; off-centre the deflected shape "
        "under the tip is steeply sloped, so this constraint costs more (rigid/pressure grows with p and "
        "with "
        "the tip radius); (2) 3-D elasticity adds transverse shear and local indentation that Kirchhoff "
        "theory "
        "ignores (more deflection, of order (t/a)^2 ln(a/r) relative to bending: 1-2 % for t = 1.6 mm, more "
        "off-centre where the bending deflection (a^2-p^2)^2 shrinks), while a pressure patch of finite "
        "radius "
        "deflects its centre less than a point load; the two partly cancel, so with converged 10-node meshes "
        "the difference is below 1 % (convergence table: coarse meshes are stiffer, 4-node elements lock); "
        "(3) a clamped 3-D rim face is not exactly Roark's clamped edge.\n\n"
     << "## Convergence (p = 0)\n\n| order | refine | nodes | dofs | centre error (%) | profile error (%) | "
        "time (s) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [s, refine] : conv)
    md << "| " << s.order << " | " << refine << " | " << s.nodes << " | " << s.dofs << " | "
       << 100 * s.centre_error << " | " << 100 * s.profile_error << " | " << s.seconds << " |\n";
}

// The floor: centre deflection within 2 % of eq. 4.1 and profile within 2 % of eq. 4.2's maximum.
// Which meshes meet it, stated outright.
void write_floor(std::ostream& md, const mesh::Scene& scene, const std::vector<StudyPoint>& points,
                 const std::vector<ConvergencePoint>& conv) {
  constexpr double kFloor = 0.02;
  const auto meets = [&](const StudyPoint& s) {
    return std::abs(s.centre_error) <= kFloor && std::abs(s.profile_error) <= kFloor;
  };
  const auto worst_error = [](const StudyPoint& s) {
    return std::max(std::abs(s.centre_error), std::abs(s.profile_error));
  };
  int ok = 0;
  const StudyPoint* worst = nullptr;
  for (const auto& s : points) {
    ok += meets(s) ? 1 : 0;
    if (!worst || worst_error(s) > worst_error(*worst)) worst = &s;
  }
  md << "\n## The 2 % floor (centre and profile within 2 % of eqs. 4.1 / 4.2)\n\n"
     << "This mesh (order " << scene.mesh.order << ", edge " << scene.mesh.edge_length << " mm / 2^"
     << scene.mesh.refine << "): " << ok << " of " << points.size() << " configurations meet it";
  if (worst)
    md << "; worst at p = " << worst->load_radius << " mm, t = " << worst->thickness << " mm, tip "
       << worst->tip_radius << " mm: centre " << 100 * worst->centre_error << " %, profile "
       << 100 * worst->profile_error << " %";
  for (const bool meeting : {true, false}) {
    md << (meeting ? ".\n\nConvergence meshes that meet it at p = 0: " : ". Those that miss it: ");
    bool any = false;
    for (const auto& [s, refine] : conv)
      if (meets(s) == meeting) {
        md << (any ? ", " : "") << "order " << s.order << " refine " << refine;
        if (meeting)
          md << " (" << s.nodes << " nodes)";
        else
          md << " (centre " << 100 * s.centre_error << " %)";
        any = true;
      }
    md << (any ? "" : "none");
  }
  md << ". The session keeps the default mesh (order 2, refine 0): a finer one multiplies the "
        "factor a 30 Hz solve must read.\n";
  md << "\nTables: force_deflection.csv, stiffness.csv, profiles.csv, convergence.csv.\n";
}

}  // namespace

std::vector<std::filesystem::path> compare(const CompareOptions& options, const std::filesystem::path& dir) {
  const mesh::Scene scene = mesh::load_scene(options.scene, options.overrides);
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() + ": compare needs a membrane scene");
  CompareOptions o = options;
  if (o.quick) {  // one thickness and tip, order 2 at refine 0 only: a smoke run for tests
    o.thicknesses = {scene.membrane.thickness};
    o.tip_radii = {scene.mesh.indenter_radius};
    o.convergence_orders = {2};
    o.convergence_refines = {0};
  }
  std::vector<double> sweep = o.deflections;
  if (sweep.empty())
    for (int i = 0; i <= 10; ++i) sweep.push_back(0.5 * i);
  for (double p : o.load_radii)
    if (!(p >= 0 && p < scene.membrane.radius))
      throw std::invalid_argument("--load-radii: " + std::to_string(p) + " mm is not in [0, radius)");
  std::filesystem::create_directories(dir);
  const int total = static_cast<int>(o.load_radii.size() * o.thicknesses.size() * o.tip_radii.size() +
                                     o.convergence_orders.size() * o.convergence_refines.size());
  int done = 0;
  const std::vector<StudyPoint> points = sweep_configurations(scene, o, sweep, dir, done, total);
  const std::vector<ConvergencePoint> conv = convergence(scene, o, dir, done, total);
  report_progress(done, total, "done");

  std::ofstream md(dir / "summary.md");
  if (!md) throw std::runtime_error((dir / "summary.md").string() + ": cannot write");
  md << std::fixed << std::setprecision(2);
  write_tables(md, scene, points, conv);
  write_floor(md, scene, points, conv);
  std::vector<std::filesystem::path> files;
  for (const char* f :
       {"force_deflection.csv", "stiffness.csv", "profiles.csv", "convergence.csv", "summary.md"})
    files.push_back(dir / f);
  std::cerr << "compare: wrote " << dir.string()
            << "/{force_deflection,stiffness,profiles,convergence}.csv, summary.md\n";
#ifdef BEATSIM_WITH_VTK
  if (o.charts) {  // the plots of the tables (render/compare_charts.hpp)
    const auto charts = render::write_compare_charts(dir, render::read_compare_tables(dir));
    std::cerr << "compare: wrote " << charts.size() << " charts (force_deflection_p*.png, convergence.png)\n";
    files.insert(files.end(), charts.begin(), charts.end());
  }
#endif
  return files;
}

}  // namespace beatsim::app::experiments
