#include "mesh/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

// The scene keys: one row each, read in this order (the kind's geometry, then the common keys)
// by the validator below and listed by scene_keys() (`beatsim scene --keys`). Cross-key rules
// run right after the row that completes them.
enum class Check { text, positive, non_negative, open_range, closed_range, whole, dots };

struct KeyRow {
  const char* key;
  const char* scenes;  // "all", "membrane" or "heart_patch"
  const char* unit;
  Check check;
  double lo, hi;      // open_range, closed_range, whole
  const char* why;    // appended to a range message
  const char* about;  // for the listing
  double (*get)(const Scene&) = nullptr;
  void (*set)(Scene&, double) = nullptr;
  void (*after)(Reader&, const Scene&) = nullptr;
};

#define BEATSIM_FIELD(expr)                                   \
  [](const Scene& s) { return static_cast<double>(s.expr); }, \
      [](Scene& s, double v) { s.expr = static_cast<decltype(s.expr)>(v); }

void membrane_thickness_rule(Reader& r, const Scene& s) {
  if (s.membrane.thickness >= s.membrane.radius)
    r.fail("geometry.thickness", "must be smaller than geometry.radius for a membrane");
}

void heart_thickness_rule(Reader& r, const Scene& s) {
  const HeartPatchGeometry& g = s.heart;
  if (g.thickness >= 0.5 * std::min(g.length, g.width))
    r.fail("geometry.thickness", "must be smaller than half the patch's width");
}

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<KeyRow>& key_table() {
  static const std::vector<KeyRow> rows{
      {"kind", "all", "", Check::text, 0, 0, "", "membrane or heart_patch: what is simulated"},
      {"geometry.radius", "membrane", "mm", Check::positive, 0, kInf, "", "a, radius of the clamped disc",
       BEATSIM_FIELD(membrane.radius)},
      {"geometry.thickness", "membrane", "mm", Check::positive, 0, kInf, "",
       "t, smaller than geometry.radius", BEATSIM_FIELD(membrane.thickness), membrane_thickness_rule},
      {"geometry.rim_nodes", "membrane", "", Check::whole, 3, 1024, "",
       "fixed rim nodes of the paper's 47-node surface", BEATSIM_FIELD(membrane.rim_nodes)},
      {"geometry.dots.pitch_x", "membrane", "mm", Check::positive, 0, kInf, "",
       "horizontal dot spacing (grid points strictly inside the disc; ignored with geometry.dots.points)",
       BEATSIM_FIELD(membrane.dot_pitch_x)},
      {"geometry.dots.pitch_y", "membrane", "mm", Check::positive, 0, kInf, "", "vertical dot spacing",
       BEATSIM_FIELD(membrane.dot_pitch_y)},
      {"geometry.dots.points", "membrane", "mm", Check::dots, 0, 0, "",
       "list of [x, y] dot centres inside the disc, in dot-id order, given in place of pitch_x and pitch_y"},
      {"geometry.length", "heart_patch", "mm", Check::positive, 0, kInf, "", "extent along x",
       BEATSIM_FIELD(heart.length)},
      {"geometry.width", "heart_patch", "mm", Check::positive, 0, kInf, "", "extent along y",
       BEATSIM_FIELD(heart.width)},
      {"geometry.thickness", "heart_patch", "mm", Check::positive, 0, kInf, "",
       "slab thickness, smaller than half of min(length, width)", BEATSIM_FIELD(heart.thickness)},
      {"geometry.dome_height", "heart_patch", "mm", Check::non_negative, 0, kInf, "",
       "rise of the top surface at the centre", BEATSIM_FIELD(heart.dome_height)},
      {"geometry.tracked_spacing", "heart_patch", "mm", Check::positive, 0, kInf, "",
       "grid spacing of the tracked surface points", BEATSIM_FIELD(heart.tracked_spacing),
       heart_thickness_rule},
      {"name", "all", "", Check::text, 0, 0, "", "the scene's name"},
      {"material.E", "all", "MPa", Check::positive, 0, kInf, "", "Young's modulus",
       BEATSIM_FIELD(material.E)},
      {"material.nu", "all", "", Check::open_range, -1, 0.5, " for a stable isotropic solid",
       "Poisson's ratio", BEATSIM_FIELD(material.nu)},
      {"mesh.order", "all", "", Check::whole, 1, 2, "", "1: 4-node, 2: 10-node tetrahedra",
       BEATSIM_FIELD(mesh.order)},
      {"mesh.edge_length", "all", "mm", Check::positive, 0, kInf, "",
       "target edge length on the tracked surface", BEATSIM_FIELD(mesh.edge_length)},
      {"mesh.radius_edge_ratio", "all", "", Check::closed_range, 1.1, 10, "",
       "TetGen quality bound (-q); refinement terminates only above about 1.1",
       BEATSIM_FIELD(mesh.radius_edge_ratio)},
      {"mesh.refine", "all", "", Check::whole, 0, 4, "", "each level halves mesh.edge_length",
       BEATSIM_FIELD(mesh.refine)},
      {"mesh.indenter_radius", "all", "mm", Check::positive, 0, kInf, "", "radius of the tip patch",
       BEATSIM_FIELD(mesh.indenter_radius)},
      {"rates.camera", "all", "Hz", Check::positive, 0, kInf, "", "vision rate (paper: 30, at least 20)",
       BEATSIM_FIELD(rates.camera)},
      {"rates.fem", "all", "Hz", Check::positive, 0, kInf, "", "full FEM solve rate",
       BEATSIM_FIELD(rates.fem)},
      {"rates.haptic", "all", "Hz", Check::positive, 0, kInf, "",
       "force loop rate (paper: 1000, at least 500)", BEATSIM_FIELD(rates.haptic)},
      {"rig", "all", "", Check::text, 0, 0, "", "stereo rig file (OpenCV YAML), relative to the scene file"},
  };
  return rows;
}

#undef BEATSIM_FIELD

bool for_kind(const KeyRow& row, const std::string& kind) {
  return std::string(row.scenes) == "all" || row.scenes == kind;
}

std::string fmt_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double read_number(Reader& r, const KeyRow& row) {
  const std::string key = row.key;
  switch (row.check) {
    case Check::positive:
      return r.positive(key);
    case Check::whole:
      return r.integer(key, static_cast<int>(row.lo), static_cast<int>(row.hi));
    case Check::non_negative: {
      const double v = r.number(key);
      if (v < 0) r.fail(key, "must not be negative");
      return v;
    }
    case Check::open_range: {
      const double v = r.number(key);
      if (!(v > row.lo && v < row.hi))
        r.fail(key, "must lie in (" + fmt_number(row.lo) + ", " + fmt_number(row.hi) + ")" + row.why +
                        ", got " + std::to_string(v));
      return v;
    }
    case Check::closed_range: {
      const double v = r.number(key);
      if (!(v >= row.lo && v <= row.hi))
        r.fail(key, "must lie in [" + fmt_number(row.lo) + ", " + fmt_number(row.hi) + "]" + row.why +
                        ", got " + std::to_string(v));
      return v;
    }
    default:
      throw std::logic_error("scene key table: " + key + " is not a number");
  }
}

// geometry.dots: the explicit list when given, else the grid of the pitches; every dot inside the
// disc and none twice.
void read_dots(Reader& r, Scene& s) {
  MembraneGeometry& g = s.membrane;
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
    for (const char* pitch : {"geometry.dots.pitch_x", "geometry.dots.pitch_y"})
      for (const KeyRow& row : key_table())
        if (std::string(row.key) == pitch) row.set(s, read_number(r, row));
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

// Reads every row of the kind in table order (kind and rig are read by load_scene).
void read_rows(Reader& r, Scene& s, const std::string& kind) {
  for (const KeyRow& row : key_table()) {
    const std::string key = row.key;
    if (!for_kind(row, kind) || key == "kind" || key == "rig") continue;
    if (key == "geometry.dots.pitch_x" || key == "geometry.dots.pitch_y") continue;  // read_dots
    if (row.check == Check::dots)
      read_dots(r, s);
    else if (key == "name")
      s.name = r.text(key);
    else
      row.set(s, read_number(r, row));
    if (row.after) row.after(r, s);
  }
}

std::string allowed_text(const KeyRow& row) {
  switch (row.check) {
    case Check::positive:
      return "> 0";
    case Check::non_negative:
      return ">= 0";
    case Check::open_range:
      return "(" + fmt_number(row.lo) + ", " + fmt_number(row.hi) + ")";
    case Check::closed_range:
      return "[" + fmt_number(row.lo) + ", " + fmt_number(row.hi) + "]";
    case Check::whole:
      return "whole number " + fmt_number(row.lo) + ".." + fmt_number(row.hi);
    case Check::dots:
      return "list of [x, y] inside the disc";
    case Check::text:
      break;
  }
  return std::string(row.key) == "kind" ? "membrane | heart_patch" : "text";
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
  if (kind == "membrane")
    s.kind = SceneKind::membrane;
  else if (kind == "heart_patch")
    s.kind = SceneKind::heart_patch;
  else
    r.fail("kind", "expected 'membrane' or 'heart_patch', got '" + kind + "'");
  read_rows(r, s, kind);
  const std::string rig = r.text("rig");
  s.rig = std::filesystem::absolute(file).parent_path() / rig;
  if (std::filesystem::path(rig).is_absolute()) s.rig = rig;
  r.reject_unknown();
  return s;
}

std::vector<SceneKey> scene_keys() {
  const std::vector<std::pair<std::string, Scene>> built_in{{"membrane", load_scene("membrane")},
                                                            {"heart_patch", load_scene("heart_patch")}};
  std::vector<SceneKey> keys;
  for (const KeyRow& row : key_table()) {
    SceneKey k{row.key, row.scenes, row.unit, "", allowed_text(row), row.about};
    // The built-in scenes' values: what a --set overrides (a scene file must give every key).
    std::string first;
    for (const auto& [kind, scene] : built_in) {
      if (!for_kind(row, kind)) continue;
      std::string v;
      if (row.get)
        v = fmt_number(row.get(scene));
      else if (k.key == "name" || k.key == "kind")
        v = kind;
      else if (k.key == "rig")
        v = "../rigs/default.yaml";
      else
        v = "(none: the grid)";
      if (k.default_value.empty()) {
        first = v;
        k.default_value = v;
      } else if (v != first || k.key == "name" || k.key == "kind") {
        k.default_value = first + " (heart_patch: " + v + ")";
      }
    }
    keys.push_back(k);
  }
  return keys;
}

}  // namespace beatsim::mesh
