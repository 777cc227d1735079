// beatsim scene: the scene keys (units, built-in values, allowed ranges) from the validator's own
// table, and a check of a scene file with its overrides.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "apps/command.hpp"
#include "mesh/scene.hpp"

namespace beatsim::app {
namespace {

struct SceneCmdArgs {
  SceneArgs scene;
  bool keys = false;
};

// One row per key, columns padded to their widest entry.
void print_keys() {
  std::vector<std::vector<std::string>> rows{
      {"key", "scenes", "unit", "built-in value", "allowed", "meaning"}};
  for (const mesh::SceneKey& k : mesh::scene_keys())
    rows.push_back({k.key, k.scenes, k.unit.empty() ? "-" : k.unit, k.default_value, k.allowed, k.about});
  std::vector<std::size_t> width(rows[0].size(), 0);
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  for (const auto& r : rows) {
    for (std::size_t c = 0; c + 1 < r.size(); ++c)
      std::cout << std::left << std::setw(static_cast<int>(width[c] + 2)) << r[c];
    std::cout << r.back() << "\n";
  }
}

void check(const SceneArgs& a) {
  const mesh::Scene s = mesh::load_scene(a.scene, a.overrides);
  std::cout << s.source.string() << ": valid "
            << (s.kind == mesh::SceneKind::membrane ? "membrane" : "heart_patch") << " scene '" << s.name
            << "' (E = " << s.material.E << " MPa, nu = " << s.material.nu << ", mesh order " << s.mesh.order
            << ", edge " << s.mesh.edge_length << " mm); rig " << s.rig.string() << "\n";
}

const Command command(15, [](CLI::App& root) {
  auto args = std::make_shared<SceneCmdArgs>();
  CLI::App* cmd = root.add_subcommand(
      "scene",
      "Scenes (assets/scenes/*.yaml): what is simulated, its material, mesh, rig and rates. Every key must\n"
      "be given in a scene file; --set key=value overrides one, validated like the file (units mm, MPa, "
      "Hz).\n"
      "--keys lists every key with its unit, the built-in scenes' value and the allowed range, from the\n"
      "table the validator reads by. Without --keys: checks --scene with its --set overrides.\n"
      "Example: beatsim scene --keys; beatsim scene --scene my.yaml --set material.E=5");
  add_scene_options(*cmd, args->scene);
  cmd->add_flag("--keys", args->keys, "List every scene key: unit, built-in value, allowed range, meaning");
  cmd->callback([args] {
    if (args->keys)
      print_keys();
    else
      check(args->scene);
  });
});

}  // namespace
}  // namespace beatsim::app
