// beatsim compare: the FEM-versus-Roark comparison study (CSV tables and summary.md).
#include "apps/command.hpp"
#include "apps/experiments/experiments.hpp"

namespace beatsim::app {
namespace {

struct CompareArgs {
  SceneArgs scene;
  std::string output;
  std::string load_radii = "0:10:20", thicknesses = "1.6:0.8:2.4", tip_radii = "1.5:1.5:3",
              deflection = "0:0.5:5";
  bool quick = false;
  bool charts = true;
};

void run(const CompareArgs& args) {
  experiments::CompareOptions o;
  o.scene = args.scene.scene;
  o.overrides = args.scene.overrides;
  o.load_radii = parse_range(args.load_radii, "--load-radii");
  o.thicknesses = parse_range(args.thicknesses, "--thicknesses");
  o.tip_radii = parse_range(args.tip_radii, "--tip-radii");
  o.deflections = parse_range(args.deflection, "--deflection");
  o.quick = args.quick;
  o.charts = args.charts;
  experiments::compare(o, args.output);
}

const Command command(41, [](CLI::App& root) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = root.add_subcommand(
      "compare",
      "FEM versus Roark on the clamped membrane: the paper's indentation sweep for several load radii p,\n"
      "thicknesses t and tip radii; uniform pressure on the tip patch and a rigid flat tip, against eq. "
      "4.1.\n"
      "Writes DIR/force_deflection.csv (load_radius_mm,thickness_mm,tip_radius_mm,deflection_mm,\n"
      "force_fem_N,force_fem_rigid_tip_N,force_roark_N), stiffness.csv, profiles.csv, convergence.csv\n"
      "(element order x refinement), summary.md and PNG charts (force vs deflection per p; "
      "convergence).\nLists are START:STEP:STOP or one number (mm).\n"
      "Each configuration meshes and factorises twice (seconds to minutes); progress on stderr.\n"
      "Example: beatsim compare --scene membrane -o study --load-radii 0:10:20 --set mesh.refine=1");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("-o,--output", args->output, "Output directory")->required();
  cmd->add_option("--load-radii", args->load_radii, "Load radii p (mm)")->capture_default_str();
  cmd->add_option("--thicknesses", args->thicknesses, "Membrane thicknesses t (mm)")->capture_default_str();
  cmd->add_option("--tip-radii", args->tip_radii, "Tip radii (mm)")->capture_default_str();
  cmd->add_option("--deflection", args->deflection, "Deflections of the sweep (mm)")->capture_default_str();
  cmd->add_flag("--quick", args->quick,
                "Short run: the scene's thickness and tip radius only, convergence at one level");
  cmd->add_flag("!--no-charts", args->charts, "Skip the PNG charts (they need an X server, e.g. xvfb-run)");
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
