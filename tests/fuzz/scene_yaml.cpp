// Scene YAML with --set overrides (mesh/scene.hpp): the bytes up to the first NUL are the scene
// file, each further NUL-separated piece one "key.path=value" override.
#include <cmath>

#include "mesh/scene.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace beatsim::fuzz {

void scene_yaml(const std::uint8_t* data, std::size_t size) {
  const std::string_view all = as_text(data, size);
  const auto nul = all.find('\0');
  const auto file = write_input(all.substr(0, nul), "scene.yaml");
  std::vector<std::string> overrides;
  for (auto at = nul; at != std::string_view::npos && at < all.size();) {
    const auto next = all.find('\0', at + 1);
    overrides.emplace_back(all.substr(at + 1, next == std::string_view::npos ? next : next - at - 1));
    at = next;
  }
  mesh::Scene s;
  try {
    s = mesh::load_scene(file.string(), overrides);
  } catch (const std::invalid_argument&) {
    return;
  }
  // An accepted scene is one the mesher and the loop can use: finite, positive sizes and rates.
  const double positive[] = {s.material.E,  s.membrane.radius, s.membrane.thickness,  s.heart.length,
                             s.heart.width, s.heart.thickness, s.mesh.edge_length,    s.rates.camera,
                             s.rates.fem,   s.rates.haptic,    s.mesh.indenter_radius};
  for (double v : positive)
    require(std::isfinite(v) && v > 0, "accepted scene has a size or rate " + std::to_string(v));
  require(std::isfinite(s.material.nu) && s.material.nu > -1 && s.material.nu < 0.5,
          "accepted scene has Poisson's ratio " + std::to_string(s.material.nu));
  for (const auto& d : s.membrane.dots) require_finite(d, "an accepted dot centre");
}

}  // namespace beatsim::fuzz
