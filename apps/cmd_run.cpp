// beatsim run: the main job (README's first command): all three experiments on the built-in
// twin, DIR/report.md with figures and numbers, DIR/metrics.json, a .pvd series per experiment.
#include "apps/command.hpp"
#include "apps/experiments/experiments.hpp"

namespace beatsim::app {
namespace {

const Command command(0, [](CLI::App& root) {
  auto o = std::make_shared<experiments::Options>();
  CLI::App* cmd = root.add_subcommand(
      "run",
      "The main job: experiments 5.1 (indentation), 5.2 (trajectory) and the beating heart on the built-in\n"
      "digital twin; writes DIR/report.md (figures, numbers, the floors met or not), DIR/metrics.json and a\n"
      ".pvd series per experiment (open in ParaView). Needs an X server for the charts (xvfb-run -a).\n"
      "Example: beatsim run -o out");
  cmd->add_option("-o,--output", o->out, "Output directory")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "Shortened experiments (about a fifth of the time)");
  cmd->add_option("--supersample", o->supersample, "Twin anti-aliasing: samples per pixel side (1-8)")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  cmd->add_option("--seed", o->seed, "Seed of the twin's and the sensor's noise")->capture_default_str();
  cmd->add_flag("!--no-charts", o->charts, "Skip the PNG charts (no X server needed)");
  cmd->callback([o] { experiments::main_job(*o); });
});

}  // namespace
}  // namespace beatsim::app
