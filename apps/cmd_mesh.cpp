// beatsim mesh: the scene's tetrahedral mesh to .vtu / TetGen files, its surfaces, its statistics.
#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>

#include "apps/command.hpp"
#include "mesh/heart_patch.hpp"
#include "mesh/io.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/membrane.hpp"
#include "mesh/quality.hpp"
#include "mesh/scene.hpp"
#include "mesh/surface.hpp"
#ifdef BEATSIM_WITH_VTK
#include "render/vtk_io.hpp"
#endif

namespace beatsim::app {
namespace {

struct MeshArgs {
  SceneArgs scene;
  std::string output;
  std::string surface;
  std::string paper_surface;
  std::string tetgen;
  std::vector<std::string> tips;
  bool stats = false;
};

Eigen::Vector2d parse_tip(const std::string& text) {
  const auto comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    std::size_t used_x = 0, used_y = 0;
    const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
    const Eigen::Vector2d p(std::stod(xs, &used_x), std::stod(ys, &used_y));
    if (used_x != xs.size() || used_y != ys.size() || !p.allFinite()) throw std::invalid_argument("junk");
    return p;
  } catch (const std::logic_error&) {
    throw std::invalid_argument("--tip \"" + text + "\": expected X,Y in mm, for example --tip 10,-5");
  }
}

// The volume mesh with its node sets, through the project's one .vtu writer (render/vtk_io.hpp).
void write_volume(const mesh::TetMesh& m, const std::string& file) {
#ifdef BEATSIM_WITH_VTK
  render::VolumeFields sets;
  sets.node_sets = true;
  render::write_vtu(file, m, sets);
#else
  (void)m;
  throw std::invalid_argument("-o " + file + ": .vtu output needs a build with VTK (BEATSIM_WITH_VTK)");
#endif
}

void run(const MeshArgs& args) {
  const mesh::Scene scene = mesh::load_scene(args.scene.scene, args.scene.overrides);
  if (args.output.empty() && args.surface.empty() && args.paper_surface.empty() && args.tetgen.empty() &&
      !args.stats)
    throw std::invalid_argument(
        "beatsim mesh: nothing to do: give -o FILE.vtu, --surface, --tetgen or --stats");
  const bool membrane = scene.kind == mesh::SceneKind::membrane;
  if (!membrane && (!args.tips.empty() || !args.paper_surface.empty()))
    throw std::invalid_argument("--tip and --paper-surface need a membrane scene, " + scene.source.string() +
                                " is a heart patch");
  std::cerr << "mesh: meshing " << scene.name << " ..." << std::flush;
  const auto start = std::chrono::steady_clock::now();
  mesh::TetMesh m;
  if (membrane && !args.tips.empty()) {
    std::vector<Eigen::Vector2d> tips;
    for (const auto& t : args.tips) tips.push_back(parse_tip(t));
    m = mesh::make_membrane_mesh(scene, tips);
  } else {
    m = mesh::make_mesh(scene);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << " " << m.node_count() << " nodes, " << m.tet_count() << " tets in " << seconds << " s\n";

  if (!args.output.empty()) write_volume(m, args.output);
  if (!args.tetgen.empty()) mesh::write_tetgen(m, args.tetgen);
  if (!args.surface.empty()) mesh::write_surface(mesh::boundary_surface(m), args.surface);
  if (!args.paper_surface.empty()) mesh::write_surface(mesh::paper_surface(m), args.paper_surface);
  if (!args.stats) return;

  const auto dihedral = mesh::dihedral_range(m);
  const double volume = mesh::total_volume(m);
  double reference = 0;
  std::string reference_name;
  if (membrane) {
    const auto& g = scene.membrane;
    reference = std::numbers::pi * g.radius * g.radius * g.thickness;
    reference_name = "pi a^2 t";
  } else {  // the dome shear keeps volume: the slab holds the flat elliptic prism's volume
    const auto& g = scene.heart;
    reference = std::numbers::pi * g.length / 2 * g.width / 2 * g.thickness;
    reference_name = "pi A B thickness";
  }
  std::cout.precision(6);
  std::cout << "scene: " << scene.name << "\n"
            << "order: " << m.order() << "\n"
            << "edge_length_mm: " << std::ldexp(scene.mesh.edge_length, -scene.mesh.refine) << "\n"
            << "nodes: " << m.node_count() << "\n"
            << "tets: " << m.tet_count() << "\n"
            << "min_dihedral_deg: " << dihedral.min_deg << "\n"
            << "max_dihedral_deg: " << dihedral.max_deg << "\n"
            << "max_radius_edge_ratio: " << mesh::max_radius_edge_ratio(m) << "\n"
            << "volume_mm3: " << volume << "\n"
            << "reference_volume_mm3: " << reference << " (" << reference_name << ")\n"
            << "volume_relative_error: " << (volume - reference) / reference << "\n";
  if (membrane) {
    const int n = mesh::membrane_rim_segments(scene);
    std::cout << "rim_polygon_segments: " << n << " (polygon area deficit "
              << 1 - std::sin(2 * std::numbers::pi / n) / (2 * std::numbers::pi / n) << ")\n";
  }
  std::cout << "mesh_seconds: " << seconds << "\n";
  for (const auto& [name, ids] : m.node_sets) std::cout << "set " << name << ": " << ids.size() << "\n";
}

const Command command(30, [](CLI::App& root) {
  auto args = std::make_shared<MeshArgs>();
  CLI::App* cmd = root.add_subcommand(
      "mesh",
      "Tetrahedral mesh of the scene (TetGen, radius-edge ratio <= mesh.radius_edge_ratio), edges\n"
      "up to mesh.edge_length / 2^mesh.refine, 4- or 10-node tets (mesh.order).\n"
      "Membrane: a disc whose top face carries the fiducial dots and rim nodes as exact nodes, and\n"
      "a finer patch under each indenter tip, swept through the thickness in layers of prisms;\n"
      "heart patch: a slab under an ellipsoid cap with a grid of tracked surface nodes.\n"
      "Lengths in mm. Node sets (rim, clamp, dots, top, bottom, indenter, tipK / tracked, base, top)\n"
      "go into the .vtu as point arrays \"set:<name>\" (index in the set, -1 outside).\n"
      "Example: beatsim mesh --scene membrane --set mesh.refine=1 -o membrane.vtu --surface skin.ply "
      "--stats");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("-o,--output", args->output, "Volume mesh, VTK XML .vtu (open it in ParaView)");
  cmd->add_option("--surface", args->surface,
                  "Boundary triangles, outward, as .ply/.obj/.off/.stl (OpenMesh)");
  cmd->add_option("--paper-surface", args->paper_surface,
                  "Membrane only: the paper's 47-node surface (dots + rim, Delaunay) as .ply/.obj/.off");
  cmd->add_option("--tetgen", args->tetgen, "Also write TetGen BASE.node and BASE.ele (zero-based)");
  cmd->add_option("--tip", args->tips,
                  "Membrane only: indenter tip centre X,Y in mm (repeatable; default one tip at 0,0; "
                  "write negative ones as --tip=-10,5); node sets tip0, tip1, ...");
  cmd->add_flag("--stats", args->stats, "Print node/tet counts, dihedral angles, volume vs the exact solid");
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
