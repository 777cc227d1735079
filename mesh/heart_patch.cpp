// mesh/heart_patch.cpp
#include "mesh/heart_patch.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "mesh/detail/extrude.hpp"
#include "mesh/detail/prism.hpp"
#include "mesh/detail/sizing.hpp"
#include "mesh/quality.hpp"
#include "mesh/tetgen_mesher.hpp"

namespace beatsim::mesh {
namespace {

std::string where(const Scene& s) { return s.source.empty() ? std::string("scene") : s.source.string(); }

}  // namespace

double heart_top_height(const HeartPatchGeometry& g, double x, double y) {
  const double A = g.length / 2, B = g.width / 2;
  return g.dome_height * (1 - (x / A) * (x / A) - (y / B) * (y / B));
}

std::vector<Eigen::Vector2d> heart_tracked_points(const HeartPatchGeometry& g) {
  const double s = g.tracked_spacing;
  const double A = g.length / 2 - s / 2, B = g.width / 2 - s / 2;
  std::vector<Eigen::Vector2d> pts;
  if (!(s > 0) || !(A > 0) || !(B > 0)) return pts;
  const int ni = static_cast<int>(std::floor(A / s)), nj = static_cast<int>(std::floor(B / s));
  for (int j = nj; j >= -nj; --j)
    for (int i = -ni; i <= ni; ++i) {
      const double x = i * s, y = j * s;
      if ((x / A) * (x / A) + (y / B) * (y / B) <= 1.0 + 1e-12) pts.emplace_back(x, y);
    }
  return pts;
}

TetMesh make_heart_patch_mesh(const Scene& scene) {
  if (scene.kind != SceneKind::heart_patch) throw SceneError(where(scene) + ": not a heart_patch scene");
  const HeartPatchGeometry& g = scene.heart;
  for (const auto& [key, v] : {std::pair<const char*, double>{"length", g.length},
                               {"width", g.width},
                               {"thickness", g.thickness},
                               {"tracked_spacing", g.tracked_spacing}})
    if (!(v > 0) || !std::isfinite(v))
      throw SceneError(where(scene) + ": geometry." + key + " must be a positive number of mm");
  if (!(g.dome_height >= 0) || !std::isfinite(g.dome_height))
    throw SceneError(where(scene) + ": geometry.dome_height must be >= 0 mm");
  const double h = detail::target_edge(scene);
  const double A = g.length / 2, B = g.width / 2;
  const double tol = 1e-9 * std::max(A, B);

  detail::PrismInput in;
  in.z_top = 0;
  in.z_bottom = -g.thickness;
  in.ring_size = h;
  // Ramanujan's approximation of the ellipse perimeter sets the outline's vertex count.
  const double perimeter = std::numbers::pi * (3 * (A + B) - std::sqrt((3 * A + B) * (A + 3 * B)));
  const int n = std::max(16, static_cast<int>(std::ceil(perimeter / h)));
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    in.ring.emplace_back(A * std::cos(phi), B * std::sin(phi));
  }
  const std::vector<Eigen::Vector2d> tracked = heart_tracked_points(g);
  if (tracked.empty())
    throw SceneError(where(scene) + ": geometry.tracked_spacing " + std::to_string(g.tracked_spacing) +
                     " mm leaves no tracked point inside the patch");
  in.top_points = tracked;
  in.top_point_sizes.assign(tracked.size(), h);

  // Pass 1: TetGen meshes the flat prism; only its top face is kept, a sized triangulation of the
  // ellipse with the tracked points as vertices.
  TetgenOptions opt;
  opt.radius_edge_ratio = scene.mesh.radius_edge_ratio;
  opt.max_volume = detail::regular_tet_volume(h);
  TetMesh flat;
  try {
    flat = tetrahedralize_plc(detail::prism_plc(in), opt);
  } catch (const std::invalid_argument& e) {
    throw SceneError(where(scene) + ": meshing the heart patch failed: " + e.what());
  }
  const std::vector<std::array<int, 3>> top_tris = detail::faces_in_plane(flat, 0, tol);
  std::vector<int> local(static_cast<std::size_t>(flat.node_count()), -1);
  for (const auto& tri : top_tris)
    for (int v : tri) local[static_cast<std::size_t>(v)] = 0;
  int nt = 0;  // top vertices
  for (int& id : local)
    if (id == 0) id = nt++;

  // Pass 2: the curved boundary as a PLC of small planar facets: the top triangles lifted onto the
  // dome, the same triangles lowered by the thickness for the base, and vertical side quads (each
  // is planar: its top and bottom edges are parallel, a thickness apart). TetGen fills it with
  // -Y, so the boundary keeps these exact vertices and every surface node lies on its surface.
  Plc curved;
  curved.points.resize(2 * nt, 3);
  for (int v = 0; v < flat.node_count(); ++v) {
    const int i = local[static_cast<std::size_t>(v)];
    if (i < 0) continue;
    const double x = flat.nodes(v, 0), y = flat.nodes(v, 1);
    const double z = std::max(0.0, heart_top_height(g, x, y));  // >= 0 inside the inscribed polygon
    curved.points.row(i) << x, y, z;
    curved.points.row(nt + i) << x, y, z - g.thickness;
  }
  std::map<std::pair<int, int>, int> edge_uses;  // directed top edges; outline edges appear once
  for (const auto& tri : top_tris) {
    const int a = local[static_cast<std::size_t>(tri[0])], b = local[static_cast<std::size_t>(tri[1])],
              c = local[static_cast<std::size_t>(tri[2])];
    curved.facets.push_back({{a, b, c}});
    curved.facets.push_back({{nt + a, nt + c, nt + b}});
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
      ++edge_uses[{std::min(p, q), std::max(p, q)}];
  }
  // Side quads would be thickness / h times taller than wide: split them into layers of about h.
  const int side_layers = std::max(1, static_cast<int>(std::lround(g.thickness / h)));
  std::map<int, std::vector<int>> column;  // top outline vertex -> its ids from top to base
  for (const auto& [e, uses] : edge_uses)
    if (uses == 1)
      for (int v : {e.first, e.second}) column[v];
  int next_id = 2 * nt;
  for (auto& [v, ids] : column) {
    ids.push_back(v);
    for (int k = 1; k < side_layers; ++k) ids.push_back(next_id++);
    ids.push_back(nt + v);
  }
  curved.points.conservativeResize(next_id, 3);
  for (const auto& [v, ids] : column)
    for (int k = 1; k < side_layers; ++k) {
      curved.points.row(ids[static_cast<std::size_t>(k)]) = curved.points.row(v);
      curved.points(ids[static_cast<std::size_t>(k)], 2) -= g.thickness * k / side_layers;
    }
  for (const auto& [e, uses] : edge_uses) {
    if (uses != 1) continue;
    const auto &ca = column[e.first], &cb = column[e.second];
    for (int k = 0; k < side_layers; ++k)
      curved.facets.push_back({{ca[static_cast<std::size_t>(k)], cb[static_cast<std::size_t>(k)],
                                cb[static_cast<std::size_t>(k + 1)], ca[static_cast<std::size_t>(k + 1)]}});
  }
  const int n_boundary = next_id;  // points of the boundary; TetGen adds interior ones after
  std::vector<bool> on_side(static_cast<std::size_t>(n_boundary), false);
  for (const auto& [v, ids] : column)
    for (int id : ids) on_side[static_cast<std::size_t>(id)] = true;
  opt.preserve_boundary = true;
  opt.order = scene.mesh.order;
  TetMesh mesh;
  try {
    mesh = tetrahedralize_plc(curved, opt);
  } catch (const std::invalid_argument& e) {
    throw SceneError(where(scene) +
                     ": filling the curved heart patch failed (try a smaller mesh.edge_length): " + e.what());
  }

  // Sets: the boundary points are the first n_boundary nodes (no Steiner points under -Y);
  // quadratic mid-edge nodes join the sets of the boundary faces they sit on.
  auto& sets = mesh.node_sets;
  for (const char* name : {"top", "base", "side", "tracked"}) sets[name];
  std::vector<char> in_top(static_cast<std::size_t>(mesh.node_count()), 0), in_base(in_top), in_side(in_top);
  for (int v = 0; v < nt; ++v) in_top[static_cast<std::size_t>(v)] = 1;
  for (int v = nt; v < 2 * nt; ++v) in_base[static_cast<std::size_t>(v)] = 1;
  for (int v = 0; v < n_boundary; ++v)
    in_side[static_cast<std::size_t>(v)] = on_side[static_cast<std::size_t>(v)];
  if (mesh.order() == 2) {
    static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    static constexpr int kMid[4][4] = {{-1, 4, 6, 7}, {4, -1, 5, 8}, {6, 5, -1, 9}, {7, 8, 9, -1}};
    // Faces with every corner on the boundary; those used by one tet only are boundary faces.
    std::map<std::array<int, 3>, std::vector<std::pair<int, int>>> candidates;
    for (int t = 0; t < mesh.tet_count(); ++t)
      for (int f = 0; f < 4; ++f) {
        std::array<int, 3> key{mesh.tets(t, kFaces[f][0]), mesh.tets(t, kFaces[f][1]),
                               mesh.tets(t, kFaces[f][2])};
        if (key[0] >= n_boundary || key[1] >= n_boundary || key[2] >= n_boundary) continue;
        std::sort(key.begin(), key.end());
        candidates[key].emplace_back(t, f);
      }
    for (const auto& [key, uses] : candidates) {
      if (uses.size() != 1) continue;
      const auto [a, b, c] = key;
      const bool all_top = c < nt;
      const bool all_base = a >= nt && c < 2 * nt;
      auto& target = all_top ? in_top : all_base ? in_base : in_side;
      const auto [t, f] = uses[0];
      for (const auto& [i, j] : {std::pair{kFaces[f][0], kFaces[f][1]}, std::pair{kFaces[f][1], kFaces[f][2]},
                                 std::pair{kFaces[f][2], kFaces[f][0]}})
        target[static_cast<std::size_t>(mesh.tets(t, kMid[i][j]))] = 1;
    }
  }
  for (int v = 0; v < mesh.node_count(); ++v) {
    if (in_top[static_cast<std::size_t>(v)]) sets["top"].push_back(v);
    if (in_base[static_cast<std::size_t>(v)]) sets["base"].push_back(v);
    if (in_side[static_cast<std::size_t>(v)]) sets["side"].push_back(v);
  }
  for (std::size_t j = 0; j < tracked.size(); ++j)
    sets["tracked"].push_back(local[static_cast<std::size_t>(2 * n) + j]);  // prism_plc layout
  return mesh;
}

}  // namespace beatsim::mesh
