// apps/command.hpp
// How subcommands join the `beatsim` command: each apps/cmd_*.cpp defines one static
// `Command` that adds its CLI11 subcommand. main.cpp knows none of them by name.
//
// Exit codes: 0 success; 1 a run that failed; 2 bad input (file, key, argument). Library code
// signals bad input with std::invalid_argument (or a subclass) and main maps it to 2.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace beatsim::app {

struct Command {
  using Add = std::function<void(CLI::App& root)>;
  Command(int order, Add add);  // order: position in --help
};

// Every subcommand that takes a scene: --scene (file or built-in name) and repeated --set.
struct SceneArgs {
  std::string scene = "membrane";
  std::vector<std::string> overrides;
};
void add_scene_options(CLI::App& cmd, SceneArgs& args);

// "a:step:b" -> a, a+step, ..., b (inclusive within rounding), or a single value "a".
std::vector<double> parse_range(const std::string& text, const std::string& option);

}  // namespace beatsim::app
