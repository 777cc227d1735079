#include "mesh/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#ifndef BEATSIM_ASSETS_DIR
#error "BEATSIM_ASSETS_DIR must be defined by the build"
#endif

namespace beatsim::mesh {
namespace {

// Every dot is tracked and checked against every other one: a bound keeps a mistyped pitch
// (0.001 mm: 6e9 grid points) from hanging the loader.
constexpr std::size_t kMaxDots = 4096;

// Reads keys from a parsed scene, remembering which it read so that unknown keys can be
// reported, and turning every problem into a SceneError that names file and key.
class Reader {
 public:
  Reader(YAML::Node root, std::string origin) : root_(std::move(root)), origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw SceneError(origin_ + ": key '" + key + "': " + problem);
  }

  YAML::Node find(const std::string& key) const {
    YAML::Node n = YAML::Clone(root_);
    std::stringstream parts(key);
    std::string part;
    while (std::getline(parts, part, '.')) {
      if (!n.IsMap() || !n[part]) return YAML::Node(YAML::NodeType::Undefined);
      n.reset(n[part]);
    }
    return n;
  }

  bool has(const std::string& key) const { return find(key).IsDefined(); }

  YAML::Node require(const std::string& key) {
    YAML::Node n = find(key);
    if (!n.IsDefined() || n.IsNull()) fail(key, "missing (required)");
    mark(key);
    return n;
  }

  double number(const std::string& key) {
    YAML::Node n = require(key);
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(key, "expected a finite number, got " + describe(n));
    return v;
  }

  double positive(const std::string& key) {
    const double v = number(key);
    if (!(v > 0)) fail(key, "must be positive, got " + fmt(v));
    return v;
  }

  int integer(const std::string& key, int lo, int hi) {
    YAML::Node n = require(key);
    int v = 0;
    double d = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, d) || d != std::floor(d) ||
        !YAML::convert<int>::decode(n, v))
      fail(key, "expected a whole number, got " + describe(n));
    if (v < lo || v > hi)
      fail(key, "must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " +
                    std::to_string(v));
    return v;
  }

  std::string text(const std::string& key) {
    YAML::Node n = require(key);
    if (!n.IsScalar()) fail(key, "expected text, got " + describe(n));
    return n.Scalar();
  }

  // Every key present in the file must have been read; anything else is a typo or a key of
  // another scene kind.
  void reject_unknown() const { walk(root_, ""); }

 private:
  void mark(const std::string& key) {
    used_.insert(key);
    for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1))
      used_.insert(key.substr(0, dot));
  }

  void walk(const YAML::Node& n, const std::string& prefix) const {
    if (!n.IsMap()) return;
    for (const auto& kv : n) {
      const std::string key =
          prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
      if (!used_.count(key)) {
        throw SceneError(origin_ + ": key '" + key + "': unknown key (see assets/scenes/" +
                         "membrane.yaml for the accepted keys)");
      }
      walk(kv.second, key);
    }
  }

  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

  static std::string describe(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

  YAML::Node root_;
  std::string origin_;
  std::set<std::string> used_;
};

// Applies "a.b.c=value" to the YAML tree; the value is parsed as YAML, so lists work too.
void apply_override(YAML::Node& root, const std::string& assignment, const std::string& file) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(file + ": --set '" + assignment + "': expected key.path=value");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw SceneError(file + ": --set '" + assignment + "': value is not valid YAML: " + e.msg);
  }
  YAML::Node n = root;
  std::stringstream parts(key);
  std::string part;
  std::vector<std::string> path;
  while (std::getline(parts, part, '.')) path.push_back(part);
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    if (n[path[i]] && !n[path[i]].IsMap())
      throw SceneError(file + ": --set '" + assignment + "': '" + path[i] + "' is not a section");
    n.reset(n[path[i]]);
  }
  n[path.back()] = value;
}

void read_common(Reader& r, Scene& s) {
  s.name = r.text("name");
  s.material.E = r.positive("material.E");
  s.material.nu = r.number("material.nu");
  // Isotropic linear elasticity needs -1 < nu < 0.5 for a positive-definite stiffness.
  if (!(s.material.nu > -1.0 && s.material.nu < 0.5))
    r.fail("material.nu",
           "must lie in (-1, 0.5) for a stable isotropic solid, got " + std::to_string(s.material.nu));
  s.mesh.order = r.integer("mesh.order", 1, 2);
  s.mesh.edge_length = r.positive("mesh.edge_length");
  s.mesh.radius_edge_ratio = r.number("mesh.radius_edge_ratio");
  // TetGen's Delaunay refinement terminates only for radius-edge bounds above ~1.1.
  if (!(s.mesh.radius_edge_ratio >= 1.1 && s.mesh.radius_edge_ratio <= 10))
    r.fail("mesh.radius_edge_ratio",
           "must lie in [1.1, 10], got " + std::to_string(s.mesh.radius_edge_ratio));
  s.mesh.refine = r.integer("mesh.refine", 0, 4);
  s.mesh.indenter_radius = r.positive("mesh.indenter_radius");
  s.rates.camera = r.positive("rates.camera");
  s.rates.fem = r.positive("rates.fem");
  s.rates.haptic = r.positive("rates.haptic");
}

void read_membrane(Reader& r, Scene& s) {
  MembraneGeometry& g = s.membrane;
  g.radius = r.positive("geometry.radius");
  g.thickness = r.positive("geometry.thickness");
  if (g.thickness >= g.radius)
    r.fail("geometry.thickness", "must be smaller than geometry.radius for a membrane");
  g.rim_nodes = r.integer("geometry.rim_nodes", 3, 1024);
  if (r.has("geometry.dots.points")) {
    YAML::Node pts = r.require("geometry.dots.points");
    if (!pts.IsSequence() || pts.size() == 0)
      r.fail("geometry.dots.points", "expected a non-empty list of [x, y] pairs in mm");
    if (pts.size() > kMaxDots)
      r.fail("geometry.dots.points", "more than " + std::to_string(kMaxDots) + " dots");
    for (size_t i = 0; i < pts.size(); ++i) {
      const std::string key = "geometry.dots.points[" + std::to_string(i) + "]";
      double x = 0, y = 0;
      if (!pts[i].IsSequence() || pts[i].size() != 2 || !YAML::convert<double>::decode(pts[i][0], x) ||
          !YAML::convert<double>::decode(pts[i][1], y) || !std::isfinite(x) || !std::isfinite(y))
        r.fail(key, "expected [x, y] in mm");
      g.dots.emplace_back(x, y);
    }
  } else {
    g.dot_pitch_x = r.positive("geometry.dots.pitch_x");
    g.dot_pitch_y = r.positive("geometry.dots.pitch_y");
    const double cells =
        (2 * std::ceil(g.radius / g.dot_pitch_x) + 1) * (2 * std::ceil(g.radius / g.dot_pitch_y) + 1);
    if (!(cells <= static_cast<double>(kMaxDots)))
      r.fail("geometry.dots", "pitch_x " + std::to_string(g.dot_pitch_x) + " and pitch_y " +
                                  std::to_string(g.dot_pitch_y) + " mm give more than " +
                                  std::to_string(kMaxDots) + " grid points in the disc");
    g.dots = dot_grid(g.radius, g.dot_pitch_x, g.dot_pitch_y);
  }
  for (size_t i = 0; i < g.dots.size(); ++i) {
    if (g.dots[i].norm() >= g.radius)
      r.fail("geometry.dots", "dot " + std::to_string(i) + " at (" + std::to_string(g.dots[i].x()) + ", " +
                                  std::to_string(g.dots[i].y()) + ") mm lies outside the disc of radius " +
                                  std::to_string(g.radius));
    for (size_t j = 0; j < i; ++j)
      if ((g.dots[i] - g.dots[j]).norm() < 1e-6)
        r.fail("geometry.dots", "dots " + std::to_string(j) + " and " + std::to_string(i) + " coincide");
  }
  if (g.dots.empty()) r.fail("geometry.dots", "no dot lies inside the disc");
}

void read_heart(Reader& r, Scene& s) {
  HeartPatchGeometry& g = s.heart;
  g.length = r.positive("geometry.length");
  g.width = r.positive("geometry.width");
  g.thickness = r.positive("geometry.thickness");
  g.dome_height = r.number("geometry.dome_height");
  if (g.dome_height < 0) r.fail("geometry.dome_height", "must not be negative");
  g.tracked_spacing = r.positive("geometry.tracked_spacing");
  if (g.thickness >= 0.5 * std::min(g.length, g.width))
    r.fail("geometry.thickness", "must be smaller than half the patch's width");
}

}  // namespace

std::filesystem::path assets_dir() { return BEATSIM_ASSETS_DIR; }

std::vector<Eigen::Vector2d> dot_grid(double radius, double pitch_x, double pitch_y) {
  std::vector<Eigen::Vector2d> dots;
  const int nx = static_cast<int>(std::ceil(radius / pitch_x));
  const int ny = static_cast<int>(std::ceil(radius / pitch_y));
  for (int j = ny; j >= -ny; --j)
    for (int i = -nx; i <= nx; ++i) {
      const Eigen::Vector2d p(i * pitch_x, j * pitch_y);
      if (p.norm() < radius - 1e-9) dots.push_back(p);
    }
  return dots;
}

Scene load_scene(const std::string& file_or_name, const std::vector<std::string>& overrides) {
  std::filesystem::path file = file_or_name;
  if (!std::filesystem::exists(file) && file.extension().empty() && file.parent_path().empty())
    file = assets_dir() / "scenes" / (file_or_name + ".yaml");
  if (!std::filesystem::exists(file))
    throw SceneError(file_or_name + ": no such scene file (built-in scenes: membrane, heart_patch)");

  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw SceneError(file.string() + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw SceneError(file.string() + ": expected a mapping of scene keys at the top");
  for (const auto& o : overrides) apply_override(root, o, file.string());

  std::string origin = file.string();
  if (!overrides.empty()) origin += " (with --set overrides)";
  Reader r(root, origin);
  Scene s;
  s.source = std::filesystem::absolute(file);
  const std::string kind = r.text("kind");
  if (kind == "membrane") {
    s.kind = SceneKind::membrane;
    read_membrane(r, s);
  } else if (kind == "heart_patch") {
    s.kind = SceneKind::heart_patch;
    read_heart(r, s);
  } else {
    r.fail("kind", "expected 'membrane' or 'heart_patch', got '" + kind + "'");
  }
  read_common(r, s);
  const std::string rig = r.text("rig");
  s.rig = std::filesystem::absolute(file).parent_path() / rig;
  if (std::filesystem::path(rig).is_absolute()) s.rig = rig;
  r.reject_unknown();
  return s;
}

}  // namespace beatsim::mesh
