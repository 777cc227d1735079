// The `beatsim` command: parses, dispatches to a subcommand, maps errors to exit codes.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "apps/command.hpp"

namespace beatsim::app {
namespace {
std::vector<std::pair<int, Command::Add>>& commands() {
  static std::vector<std::pair<int, Command::Add>> all;
  return all;
}
}  // namespace

Command::Command(int order, Add add) { commands().emplace_back(order, std::move(add)); }

void add_scene_options(CLI::App& cmd, SceneArgs& args) {
  cmd.add_option("--scene", args.scene,
                 "Scene YAML file, or a built-in scene: membrane (the paper's rubber disc), "
                 "heart_patch")
      ->capture_default_str();
  cmd.add_option(
      "--set", args.overrides,
      "Override a scene key, validated like the file; repeatable ('beatsim scene --keys' lists "
      "every key with its unit and range). Example: --set material.E=5 --set geometry.thickness=2");
}

std::vector<double> parse_range(const std::string& text, const std::string& option) {
  std::vector<double> parts;
  size_t start = 0;
  while (true) {
    const size_t colon = text.find(':', start);
    const std::string part = text.substr(start, colon == std::string::npos ? colon : colon - start);
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size())
      throw std::invalid_argument(option + " '" + text + "': expected START:STEP:STOP or a number");
    parts.push_back(v);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() == 1) return parts;
  if (parts.size() != 3 || !(parts[1] > 0) || parts[2] < parts[0])
    throw std::invalid_argument(option + " '" + text +
                                "': expected START:STEP:STOP with STEP > 0 and STOP >= START");
  std::vector<double> values;
  const int n = static_cast<int>((parts[2] - parts[0]) / parts[1] + 1e-9);
  if (n > 100000) throw std::invalid_argument(option + " '" + text + "': more than 100000 values");
  for (int i = 0; i <= n; ++i) values.push_back(parts[0] + i * parts[1]);
  return values;
}

}  // namespace beatsim::app

int main(int argc, char** argv) {
  CLI::App app{
      "beatsim: stereo vision tracks a deforming membrane or beating-heart surface, a condensed\n"
      "linear FEM turns the tracked nodes into forces, and a 1 kHz haptic loop renders them.\n"
      "It rebuilds 'A Novel approach to Robotic Cardiac Surgery using Haptics and Vision' with FEM\n"
      "in place of the paper's closed-form Roark formula (kept as the validation oracle).\n"
      "Units: mm, N, MPa, s. Run 'beatsim <command> --help' for each command."};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show the help of every command");
  auto& all = beatsim::app::commands();
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, add] : all) add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "beatsim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "beatsim: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
