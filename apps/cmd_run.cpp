// beatsim run: the main job on the built-in default scene (README's first command).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/command.hpp"
#include "fem/roark.hpp"
#include "mesh/io.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"

namespace beatsim::app {
namespace {

struct RunArgs {
  SceneArgs scene;
  std::string output = "out";
};

void run(const RunArgs& args) {
  const mesh::Scene scene = mesh::load_scene(args.scene.scene, args.scene.overrides);
  std::filesystem::create_directories(args.output);
  const std::filesystem::path dir = args.output;
  std::cerr << "run: [1/2] meshing " << scene.name << "\n";
  const mesh::TetMesh m = mesh::make_mesh(scene);
  mesh::write_vtu(m, dir / (scene.name + ".vtu"));
  std::cerr << "run:       " << m.node_count() << " nodes, " << m.tet_count() << " tets -> "
            << (dir / (scene.name + ".vtu")).string() << "\n";
  if (scene.kind == mesh::SceneKind::membrane) {
    std::cerr << "run: [2/2] Roark force table (paper eq. 4.1) for the indentation sweep\n";
    const fem::Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius,
                           scene.membrane.thickness};
    std::ofstream csv(dir / "roark_force_deflection.csv");
    csv << "deflection_mm,force_N\n";
    for (double y : parse_range("0:0.5:5", "sweep"))
      csv << y << "," << fem::roark_force_from_deflection(y, 0, plate) << "\n";
  }
  std::cout << "run: results in " << dir.string() << "\n";
}

const Command command(0, [](CLI::App& root) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd =
      root.add_subcommand("run",
                          "The main job on the built-in default scene: writes every result under -o DIR.\n"
                          "Example: beatsim run -o out");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("-o,--output", args->output, "Output directory")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
