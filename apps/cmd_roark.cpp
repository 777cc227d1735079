// beatsim roark: the paper's closed-form force model (eqs. 4.1, 4.2) as a CSV table.
#include <iostream>

#include "apps/command.hpp"
#include "fem/roark.hpp"
#include "mesh/scene.hpp"

namespace beatsim::app {
namespace {

struct RoarkArgs {
  SceneArgs scene;
  std::string deflection;
  std::string force;
  double load_radius = 0;
};

void run(const RoarkArgs& args) {
  const mesh::Scene scene = mesh::load_scene(args.scene.scene, args.scene.overrides);
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() + ": the Roark oracle needs a membrane scene");
  const fem::Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius,
                         scene.membrane.thickness};
  if (!(args.load_radius >= 0 && args.load_radius < plate.radius))
    throw std::invalid_argument("--load-radius " + std::to_string(args.load_radius) +
                                ": must lie in [0, radius) = [0, " + std::to_string(plate.radius) + ")");
  std::cout.precision(10);
  if (!args.force.empty()) {
    std::cout << "force_N,deflection_mm\n";
    for (double W : parse_range(args.force, "--force"))
      std::cout << W << "," << fem::roark_deflection_at_load(W, args.load_radius, plate) << "\n";
  } else {
    std::cout << "deflection_mm,force_N\n";
    for (double y : parse_range(args.deflection.empty() ? "0:0.5:5" : args.deflection, "--deflection"))
      std::cout << y << "," << fem::roark_force_from_deflection(y, args.load_radius, plate) << "\n";
  }
}

const Command command(20, [](CLI::App& root) {
  auto args = std::make_shared<RoarkArgs>();
  CLI::App* cmd = root.add_subcommand(
      "roark",
      "Closed-form force/deflection of the clamped membrane (the paper's eq. 4.1, Roark).\n"
      "Thin-plate theory for a point load W at radius p: y = 3W(a^2-p^2)^2(1-nu^2)/(4 E pi a^2 t^3).\n"
      "Prints CSV; by default the paper's indentation sweep 0:0.5:5 mm.\n"
      "Example: beatsim roark --scene membrane --deflection 0:0.5:5 --load-radius 10");
  add_scene_options(*cmd, args->scene);
  auto* d = cmd->add_option("--deflection", args->deflection,
                            "Deflections START:STEP:STOP in mm -> CSV deflection_mm,force_N");
  cmd->add_option("--force", args->force, "Forces START:STEP:STOP in N -> CSV force_N,deflection_mm")
      ->excludes(d);
  cmd->add_option("--load-radius", args->load_radius, "Radial distance p of the load from the centre, mm")
      ->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
