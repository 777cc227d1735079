// mesh/heart_patch.cpp
#include "mesh/heart_patch.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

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

  TetgenOptions opt;
  opt.radius_edge_ratio = scene.mesh.radius_edge_ratio;
  opt.max_volume = detail::regular_tet_volume(h);
  opt.order = scene.mesh.order;
  TetMesh mesh = tetrahedralize_plc(detail::prism_plc(in), opt);

  auto& sets = mesh.node_sets;
  for (const char* name : {"top", "base", "side", "tracked"}) sets[name];
  for (int v = 0; v < mesh.node_count(); ++v) {
    const double z = mesh.nodes(v, 2);
    if (std::abs(z) <= tol) sets["top"].push_back(v);
    if (std::abs(z + g.thickness) <= tol) sets["base"].push_back(v);
    if (detail::on_outline(in.ring, Eigen::Vector2d(mesh.nodes(v, 0), mesh.nodes(v, 1)), tol))
      sets["side"].push_back(v);
  }
  for (std::size_t j = 0; j < tracked.size(); ++j) sets["tracked"].push_back(2 * n + static_cast<int>(j));

  // Shear the flat prism onto the dome. phi >= 0 inside the inscribed outline polygon.
  for (int v = 0; v < mesh.node_count(); ++v)
    mesh.nodes(v, 2) += std::max(0.0, heart_top_height(g, mesh.nodes(v, 0), mesh.nodes(v, 1)));
  if (mesh.order() == 2) {  // the map is not affine: put mid-edge nodes back on straight edges
    static constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
    for (int t = 0; t < mesh.tet_count(); ++t)
      for (int e = 0; e < 6; ++e)
        mesh.nodes.row(mesh.tets(t, 4 + e)) =
            0.5 * (mesh.nodes.row(mesh.tets(t, kEdges[e][0])) + mesh.nodes.row(mesh.tets(t, kEdges[e][1])));
  }
  for (int t = 0; t < mesh.tet_count(); ++t)
    if (!(tet_volume(mesh, t) > 0))
      throw std::logic_error("heart patch: the dome map inverted tet " + std::to_string(t) +
                             "; use a smaller mesh.edge_length");
  return mesh;
}

}  // namespace beatsim::mesh
