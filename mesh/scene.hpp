// mesh/scene.hpp
// A scene: what is simulated (membrane or heart patch), its material, its mesh settings, the
// stereo rig that watches it and the loop rates. Loaded from YAML (assets/scenes/*.yaml) with
// every key checked; units are mm, MPa, Hz (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::mesh {

// Thrown for any bad scene input; what() names the file, the key and the problem. Bad input
// throughout beatsim derives from std::invalid_argument, which the command line maps to exit 2.
class SceneError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class SceneKind { membrane, heart_patch };

struct Material {
  double E = 27.2;   // Young's modulus, MPa (paper 5.1, epichlorohydrin rubber)
  double nu = 0.45;  // Poisson's ratio (paper 5.1)
};

// Clamped disc in the plane z = 0 (top face at z = 0, bottom at z = -thickness), centre at the
// origin. Fiducial dots lie on the top face; rim nodes on the top edge circle.
struct MembraneGeometry {
  double radius = 39.0;       // a, mm (paper 5.1)
  double thickness = 1.6;     // t, mm (not in the paper; DESIGN.md assumption)
  double dot_pitch_x = 15.0;  // mm (paper 5.1)
  double dot_pitch_y = 10.0;  // mm
  int rim_nodes = 16;         // fixed nodes of the paper's 47-node surface (paper 4.2)
  // Dot centres on the top face (mm), in dot-id order. Either the grid points strictly inside the
  // disc (the paper's 31 for the defaults) or the explicit list `geometry.dots.points`.
  std::vector<Eigen::Vector2d> dots;
};

// A cap of an ellipsoid: the top surface z = h (1 - (x/A)^2 - (y/B)^2) over the ellipse of
// semi-axes A = length/2, B = width/2, a slab of the given thickness under it; the base fixed.
struct HeartPatchGeometry {
  double length = 80.0;         // mm, extent along x
  double width = 60.0;          // mm, extent along y
  double thickness = 12.0;      // mm, slab thickness normal to the base
  double dome_height = 15.0;    // h, mm, rise of the top surface at the centre
  double tracked_spacing = 10;  // mm, grid spacing of tracked surface points
};

struct MeshSettings {
  int order = 2;                   // 1: 4-node, 2: 10-node tetrahedra
  double edge_length = 3.0;        // mm, target edge length on the tracked surface
  double radius_edge_ratio = 1.5;  // TetGen -q bound
  int refine = 0;                  // each level halves edge_length
  double indenter_radius = 1.5;    // mm, radius of the tip patch (node set "indenter")
};

struct Rates {
  double camera = 30.0;  // Hz (paper: 30, at least 20)
  double fem = 30.0;     // Hz, full solve
  double haptic = 1000;  // Hz (paper: 1000, at least 500)
};

struct Scene {
  std::string name;
  SceneKind kind = SceneKind::membrane;
  Material material;
  MembraneGeometry membrane;  // valid when kind == membrane
  HeartPatchGeometry heart;   // valid when kind == heart_patch
  MeshSettings mesh;
  std::filesystem::path rig;  // stereo rig file (absolute, resolved against the scene file)
  Rates rates;
  std::filesystem::path source;  // the file it came from
};

// Loads a scene file, or a built-in scene by name ("membrane", "heart_patch"), then applies
// overrides of the form "key.path=value" (for example "material.E=5"), validated like the file.
// Throws SceneError naming file, key and problem.
Scene load_scene(const std::string& file_or_name, const std::vector<std::string>& overrides = {});

// One scene key as `beatsim scene --keys` lists it, from the table the validator of load_scene
// reads by: every key a scene file must (or, for geometry.dots.points, may) give.
struct SceneKey {
  std::string key;            // "material.E"
  std::string scenes;         // "all", "membrane" or "heart_patch"
  std::string unit;           // "MPa"; empty: dimensionless or text
  std::string default_value;  // the built-in scene's value
  std::string allowed;        // "> 0", "(-1, 0.5)", "whole number 1..2", ...
  std::string about;
};
std::vector<SceneKey> scene_keys();

// Directory of the built-in assets (scenes, rigs), fixed at build time.
std::filesystem::path assets_dir();

// The 2-D grid points (pitch_x by pitch_y, one at the centre) strictly inside a disc of
// the given radius, in row-major order (y descending, then x ascending).
std::vector<Eigen::Vector2d> dot_grid(double radius, double pitch_x, double pitch_y);

}  // namespace beatsim::mesh
