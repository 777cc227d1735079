// beatsim reference: force and displacement of the clamped membrane from CalculiX (the truth that
// the estimators did not make), and the shipped results in assets/reference.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "apps/command.hpp"
#include "apps/reference/reference.hpp"
#include "mesh/scene.hpp"
#ifdef BEATSIM_WITH_VTK
#include "render/vtk_io.hpp"
#endif

namespace beatsim::app {
namespace {
namespace fs = std::filesystem;

struct ReferenceArgs {
  SceneArgs scene;
  std::string tip = "0,0";
  std::string depth = "0:0.5:5";
  bool nonlinear = false;
  std::string material = "linear";
  std::string out = "reference.csv";
  bool field = true;
  int level = 1;
  std::string cache;
  std::string ship;
};

Eigen::Vector2d parse_point(const std::string& text) {
  double x = 0, y = 0;
  char comma = 0, extra = 0;
  std::istringstream s(text);
  if (!(s >> x >> comma >> y) || comma != ',' || (s >> extra))
    throw std::invalid_argument("--tip '" + text + "': expected X,Y in mm, e.g. --tip 15,10");
  return {x, y};
}

reference::RunOptions run_options(const ReferenceArgs& a) {
  reference::RunOptions o;
  o.cache_dir = a.cache;
  o.progress = [](const std::string& line) { std::cerr << line << "\n"; };
  return o;
}

// One .vtu per depth (the full disc, "displacement" on the rest positions) and a .pvd whose
// "time" is the depth in mm, beside the CSV: ref.csv -> ref.pvd, ref_vtu/depth_NN.vtu.
void write_field(const reference::ReferenceResult& r, const fs::path& csv) {
#ifdef BEATSIM_WITH_VTK
  std::vector<Eigen::MatrixX3d> u;
  const mesh::TetMesh disc = reference::full_disc(r, u);
  const fs::path dir = csv.parent_path() / (csv.stem().string() + "_vtu");
  fs::create_directories(dir);
  render::PvdSeries pvd(csv.parent_path() / (csv.stem().string() + ".pvd"));
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "depth_%02zu.vtu", k);
    render::VolumeFields fields;
    fields.displacement = u[k];
    render::write_vtu(dir / name, disc, fields);
    pvd.add(r.rows[k].level, dir / name);
  }
  pvd.flush();
  std::cerr << "reference: wrote " << pvd.file().string() << " (" << r.rows.size() << " .vtu in "
            << dir.string() << "; the .pvd's time is the depth in mm)\n";
#else
  (void)r;
  throw std::invalid_argument(csv.string() + ": the .vtu field needs a build with VTK; use --no-field");
#endif
}

reference::ReferenceProblem problem_of(const ReferenceArgs& a) {
  reference::ReferenceProblem p =
      reference::membrane_problem(mesh::load_scene(a.scene.scene, a.scene.overrides));
  p.load_point = parse_point(a.tip);
  p.levels = parse_range(a.depth, "--depth");
  p.nonlinear = a.nonlinear;
  if (a.material != "linear" && a.material != "neo-hookean")
    throw std::invalid_argument("--material '" + a.material + "': expected linear or neo-hookean");
  p.material =
      a.material == "neo-hookean" ? reference::Material::neo_hookean : reference::Material::linear_elastic;
  if (p.material == reference::Material::neo_hookean && !p.nonlinear)
    throw std::invalid_argument(
        "--material neo-hookean needs --nonlinear (a hyperelastic law is a large-strain model)");
  p.mesh_level = a.level;
  return p;
}

// The results the experiments need, made by one command: linear and NLGEOM at --level, and the
// linear ones again at the finest level 4, centre and (15, 10), depths 0:0.5:5, on the scene.
void ship(const ReferenceArgs& a) {
  fs::create_directories(a.ship);
  const std::vector<Eigen::Vector2d> dots = mesh::load_scene(a.scene.scene, a.scene.overrides).membrane.dots;
  struct Run {
    bool nonlinear;
    int level;
    std::string suffix;
  };
  const std::vector<Run> runs{
      {false, a.level, "_linear"}, {true, a.level, "_nlgeom"}, {false, 4, "_linear_level4"}};
  for (const auto& [tip, tag] : {std::pair{"0,0", "centre"}, std::pair{"15,10", "15_10"}})
    for (const Run& run : runs) {
      ReferenceArgs one = a;
      one.tip = tip;
      one.depth = "0:0.5:5";
      one.nonlinear = run.nonlinear;
      one.material = "linear";
      one.level = run.level;
      const auto result = reference::solve(problem_of(one), run_options(a));
      const std::string base = (fs::path(a.ship) / ("membrane_" + std::string(tag) + run.suffix)).string();
      reference::write_csv(result, base + ".csv");
      // The dots' displacements beside the forces, for a twin that renders the reference.
      reference::write_points_csv(reference::point_displacements(result, dots), base + "_dots.csv");
      std::cerr << "reference: wrote " << base << ".csv and " << base << "_dots.csv\n";
    }
}

void run(const ReferenceArgs& a) {
  if (!a.ship.empty()) return ship(a);
  const auto result = reference::solve(problem_of(a), run_options(a));
  const fs::path csv = a.out;
  if (csv.has_parent_path()) fs::create_directories(csv.parent_path());
  reference::write_csv(result, csv);
  std::cout.precision(6);
  std::cout << "depth_mm,force_N,tip_deflection_mm\n";
  for (const auto& row : result.rows)
    std::cout << row.level << "," << row.force_N << "," << row.tip_deflection_mm << "\n";
  std::cerr << "reference: wrote " << csv.string() << " (deck " << result.deck_hash << ")\n";
  if (a.field) write_field(result, csv);
}

const Command command(22, [](CLI::App& root) {
  auto args = std::make_shared<ReferenceArgs>();
  CLI::App* cmd = root.add_subcommand(
      "reference",
      "The truth the estimators did not make: the clamped membrane solved by CalculiX (ccx, Debian\n"
      "package calculix-ccx) on its own mesh of quadratic hexahedra (half disc, mirror symmetry\n"
      "through the centre and the tip). A rigid tip of the scene's tip radius (mesh.indenter_radius),\n"
      "bonded to the top face, is pushed normal to the rest plane to each depth; the force is the\n"
      "tip's reaction. Linear, or with geometric nonlinearity (--nonlinear, CalculiX NLGEOM: one run\n"
      "with load continuation, about a minute here). Results are cached by a hash of the deck\n"
      "($BEATSIM_REFERENCE_CACHE, else ~/.cache/beatsim/reference); a cached deck is reused only when\n"
      "identical. Writes CSV depth_mm,force_N,tip_deflection_mm (mm, N) to -o, and the displacement\n"
      "field of the full disc as one .vtu per depth plus a .pvd beside it (open in ParaView; Warp By\n"
      "Vector 'displacement'). CalculiX missing, failing or not converging: exit 2.\n"
      "Examples:\n"
      "  beatsim reference --tip 0,0 --depth 0:0.5:5 -o ref.csv\n"
      "  beatsim reference --tip 15,10 --depth 0:0.5:5 --nonlinear --material neo-hookean -o nl.csv\n"
      "  beatsim reference --ship assets/reference    (regenerates the shipped results)");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("--tip", args->tip, "Tip centre X,Y on the membrane, mm (world frame, disc centre 0,0)")
      ->capture_default_str();
  cmd->add_option("--depth", args->depth, "Depths START:STEP:STOP (or one value), mm, >= 0")
      ->capture_default_str();
  cmd->add_flag("--nonlinear", args->nonlinear, "Geometric nonlinearity (CalculiX NLGEOM)");
  cmd->add_option("--material", args->material,
                  "linear (Hooke; with --nonlinear large-rotation elasticity) or neo-hookean (from E, nu; "
                  "needs --nonlinear)")
      ->capture_default_str();
  cmd->add_option("-o,--output", args->out, "CSV file; the .pvd and NAME_vtu/ go beside it")
      ->capture_default_str();
  cmd->add_flag("!--no-field", args->field, "Skip the .vtu/.pvd displacement field");
  cmd->add_option(
         "--level", args->level,
         "Reference mesh level 1 (coarse; the shipped NLGEOM results) to 4 (fine). Linear force at 5 mm, "
         "centre: level 1 is 1.24 % above level 4, level 3 0.11 % (assets/reference/README.md)")
      ->capture_default_str();
  cmd->add_option("--cache", args->cache, "Cache folder (default $BEATSIM_REFERENCE_CACHE or ~/.cache/...)");
  cmd->add_option(
      "--ship", args->ship,
      "Solve the shipped set into DIR: at 0,0 and 15,10, depths 0:0.5:5, linear and NLGEOM at --level, "
      "and linear at level 4");
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
