// mesh/membrane.cpp
#include "mesh/membrane.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "mesh/detail/extrude.hpp"
#include "mesh/detail/prism.hpp"
#include "mesh/detail/sizing.hpp"
#include "mesh/quadratic.hpp"
#include "mesh/quality.hpp"
#include "mesh/tetgen_mesher.hpp"

namespace beatsim::mesh {
namespace {

std::string where(const Scene& s) { return s.source.empty() ? std::string("scene") : s.source.string(); }

std::string xy(const Eigen::Vector2d& p) {
  std::string s = "(";  // built step by step: GCC 12 warns (-Wrestrict) on "(" + std::string
  s += std::to_string(p.x());
  s += ", ";
  s += std::to_string(p.y());
  s += ")";
  return s;
}

}  // namespace

int membrane_rim_segments(const Scene& scene) {
  const double h = detail::target_edge(scene);
  const int k = scene.membrane.rim_nodes;
  if (k < 3) throw SceneError(where(scene) + ": geometry.rim_nodes must be >= 3");
  const double per_rim_node = 2 * std::numbers::pi * scene.membrane.radius / k;
  return k * std::max(1, static_cast<int>(std::ceil(per_rim_node / h - 1e-9)));
}

int membrane_layers(const Scene& scene) {
  return std::max(1, static_cast<int>(std::lround(scene.membrane.thickness / detail::target_edge(scene))));
}

TetMesh make_membrane_mesh(const Scene& scene, const std::vector<Eigen::Vector2d>& tip_centres, int layers) {
  if (scene.kind != SceneKind::membrane) throw SceneError(where(scene) + ": not a membrane scene");
  const MembraneGeometry& g = scene.membrane;
  const double a = g.radius, t = g.thickness;
  if (!(a > 0) || !(t > 0)) throw SceneError(where(scene) + ": geometry.radius and thickness must be > 0");
  const double h = detail::target_edge(scene);
  const int n = membrane_rim_segments(scene);
  const double apothem = a * std::cos(std::numbers::pi / n);  // the polygon's inner radius
  const double tol = 1e-9 * a;

  detail::PrismInput in;
  in.z_top = 0;
  in.z_bottom = -t;
  in.ring_size = h;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    in.ring.emplace_back(a * std::cos(phi), a * std::sin(phi));
  }
  const int ndots = static_cast<int>(g.dots.size());
  for (int d = 0; d < ndots; ++d) {
    const Eigen::Vector2d& p = g.dots[static_cast<std::size_t>(d)];
    if (!(p.norm() < apothem - 0.05 * h))
      throw SceneError(where(scene) + ": geometry.dots: dot " + std::to_string(d) + " at " + xy(p) +
                       " is on or too close to the rim polygon (inner radius " + std::to_string(apothem) +
                       " mm)");
    for (int e = 0; e < d; ++e)
      if ((g.dots[static_cast<std::size_t>(e)] - p).norm() < 1e-6 * a)
        throw SceneError(where(scene) + ": geometry.dots: dots " + std::to_string(e) + " and " +
                         std::to_string(d) + " coincide at " + xy(p));
    in.top_points.push_back(p);
    in.top_point_sizes.push_back(h);
  }

  // Tip patches: a polygon inscribed in the tip circle, at least 12 sides and sides <= h.
  const double r = scene.mesh.indenter_radius;
  if (!(r > 0) || !std::isfinite(r)) throw SceneError(where(scene) + ": mesh.indenter_radius must be > 0");
  const int m = std::max(12, static_cast<int>(std::ceil(2 * std::numbers::pi * r / h)));
  const double h_tip = 2 * std::numbers::pi * r / m;
  const double snap = h_tip / 3;  // closer than this, a dot and a tip vertex are merged
  const int ntips = static_cast<int>(tip_centres.size());
  std::vector<std::vector<Eigen::Vector2d>> tip_polys;
  for (int k = 0; k < ntips; ++k) {
    const Eigen::Vector2d& c = tip_centres[static_cast<std::size_t>(k)];
    if (!c.allFinite())
      throw SceneError(where(scene) + ": tip " + std::to_string(k) + " centre is not finite");
    if (!(c.norm() + r < apothem - 0.5 * h))
      throw SceneError(where(scene) + ": mesh.indenter_radius: tip " + std::to_string(k) + " circle at " +
                       xy(c) + " with radius " + std::to_string(r) +
                       " mm crosses or touches the rim (radius " + std::to_string(a) +
                       " mm, keep half an edge length clear)");
    for (int j = 0; j < k; ++j)
      if ((c - tip_centres[static_cast<std::size_t>(j)]).norm() < 2 * r + h_tip)
        throw SceneError(where(scene) + ": tips " + std::to_string(j) + " and " + std::to_string(k) +
                         " overlap (centres closer than 2 * indenter_radius + one tip edge)");
    // Centre vertex: reuse a dot that (nearly) coincides with it.
    int centre = -1;
    for (int d = 0; d < ndots; ++d)
      if ((g.dots[static_cast<std::size_t>(d)] - c).norm() < snap) centre = d;
    if (centre < 0) {
      centre = static_cast<int>(in.top_points.size());
      in.top_points.push_back(c);
      in.top_point_sizes.push_back(h_tip);
    } else {
      in.top_point_sizes[static_cast<std::size_t>(centre)] = h_tip;
    }
    // A dot near the circle would make slivers against the polygon: turn the polygon so that a
    // vertex falls on the first such dot (the vertex then snaps onto it).
    double phase = 0;
    for (int d = 0; d < ndots; ++d) {
      const Eigen::Vector2d off = g.dots[static_cast<std::size_t>(d)] - c;
      if (d != centre && std::abs(off.norm() - r) < snap) {
        phase = std::atan2(off.y(), off.x());
        break;
      }
    }
    std::vector<int> loop;
    std::vector<Eigen::Vector2d> poly;
    for (int i = 0; i < m; ++i) {
      const double phi = phase + 2 * std::numbers::pi * i / m;
      const Eigen::Vector2d p = c + r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      int id = -1;
      for (int d = 0; d < ndots; ++d)
        if (d != centre && (g.dots[static_cast<std::size_t>(d)] - p).norm() < snap) id = d;
      if (id < 0) {
        id = static_cast<int>(in.top_points.size());
        in.top_points.push_back(p);
      }
      in.top_point_sizes.resize(in.top_points.size(), h_tip);
      in.top_point_sizes[static_cast<std::size_t>(id)] = h_tip;
      loop.push_back(id);
      poly.push_back(in.top_points[static_cast<std::size_t>(id)]);
    }
    // A dot near the circle but between two polygon vertices would make a sliver: refuse it.
    for (int d = 0; d < ndots; ++d) {
      if (std::find(loop.begin(), loop.end(), d) != loop.end() || d == centre) continue;
      const Eigen::Vector2d& p = g.dots[static_cast<std::size_t>(d)];
      if (detail::on_outline(poly, p, snap))
        throw SceneError(where(scene) + ": dot " + std::to_string(d) + " at " + xy(p) +
                         " lies on the rim of tip " + std::to_string(k) +
                         "'s patch; move the tip or change mesh.indenter_radius");
    }
    in.top_loops.push_back(loop);
    tip_polys.push_back(poly);
  }

  // TetGen meshes the slab; its top face (exact dots, rim and tip polygons, sized by -m) is then
  // swept down through the thickness in equal layers of prisms. Free tets in a slab thinner than
  // the edge length come out as slivers (min dihedral ~6 deg at the defaults); split prisms keep
  // the top triangles' quality.
  // Prism tets are a little worse than the triangles they stand on, so if the final mesh misses
  // mesh.radius_edge_ratio the top face is remeshed. When the slab is much thinner than the edge
  // length (t = 1.6 mm under edges >= 4 mm), TetGen cannot shape its tets and the Steiner points
  // it adds land on the top facet nearly collinear with the constrained points (top triangles of
  // 0.4 deg near off-centre tips): the swept prisms are then slivers (min dihedral 0.1-0.8 deg,
  // radius-edge up to 400) that lock, and the FEM comes out tens of times too stiff. A tighter
  // bound does not help there; a slab at least one edge length deep does (its top triangles are
  // faces of well-shaped tets), and only its top face is used. Attempts, first one meeting the
  // bound wins, else the best: the true slab, a slab h deep, both again under a 15% tighter
  // bound. The defaults pass at the first (finer meshes may still exceed the bound slightly:
  // --stats reports the ratio).
  const int nlayers = layers > 0 ? layers : membrane_layers(scene);
  TetgenOptions opt;
  opt.max_volume = detail::regular_tet_volume(h);
  detail::Extrusion x;
  double best = std::numeric_limits<double>::infinity();
  const double deep = std::max(t, h);
  std::vector<std::pair<double, double>> attempts;  // (slab depth, bound factor)
  for (double tighten : {1.0, 0.85}) {              // a slab under half an edge deep only as the deep one
    if (2 * t >= h) attempts.emplace_back(t, tighten);
    if (deep > t) attempts.emplace_back(deep, tighten);
  }
  for (const auto& [depth, tighten] : attempts) {
    in.z_bottom = -depth;
    opt.radius_edge_ratio = std::max(1.1, tighten * scene.mesh.radius_edge_ratio);
    TetMesh free_mesh;
    try {
      free_mesh = tetrahedralize_plc(detail::prism_plc(in), opt);
    } catch (const std::invalid_argument& e) {
      throw SceneError(where(scene) + ": meshing the membrane failed (dots or tips too close?): " + e.what());
    }
    detail::Extrusion trial =
        detail::extrude_down(free_mesh.nodes, detail::faces_in_plane(free_mesh, 0, tol), t, nlayers);
    const double ratio = max_radius_edge_ratio(trial.mesh);
    if (ratio < best) {
      best = ratio;
      x = std::move(trial);
    }
    if (best <= scene.mesh.radius_edge_ratio) break;
  }
  TetMesh mesh = scene.mesh.order == 2 ? to_quadratic(x.mesh) : std::move(x.mesh);

  // Node sets, found geometrically so that Steiner and mid-edge nodes are included.
  auto& sets = mesh.node_sets;
  for (const char* name : {"top", "bottom", "clamp", "rim", "dots", "indenter"}) sets[name];
  for (int k = 0; k < ntips; ++k) sets["tip" + std::to_string(k)];
  for (int v = 0; v < mesh.node_count(); ++v) {
    const Eigen::Vector2d p(mesh.nodes(v, 0), mesh.nodes(v, 1));
    const double z = mesh.nodes(v, 2);
    const bool top = std::abs(z) <= tol;
    if (top) sets["top"].push_back(v);
    if (std::abs(z + t) <= tol) sets["bottom"].push_back(v);
    if (detail::on_outline(in.ring, p, tol)) sets["clamp"].push_back(v);
    if (!top) continue;
    for (int k = 0; k < ntips; ++k)
      if (detail::inside_or_on(tip_polys[static_cast<std::size_t>(k)], p, tol))
        sets["tip" + std::to_string(k)].push_back(v);
  }
  const int step = n / g.rim_nodes;
  const auto top_id = [&x](int plc_id) { return x.top_of[static_cast<std::size_t>(plc_id)]; };
  for (int i = 0; i < g.rim_nodes; ++i) sets["rim"].push_back(top_id(i * step));  // angle 0 first
  for (int d = 0; d < ndots; ++d) sets["dots"].push_back(top_id(2 * n + d));      // prism_plc layout
  if (ntips > 0) {
    int nearest = 0;
    for (int k = 1; k < ntips; ++k)
      if (tip_centres[static_cast<std::size_t>(k)].norm() <
          tip_centres[static_cast<std::size_t>(nearest)].norm())
        nearest = k;
    sets["indenter"] = sets["tip" + std::to_string(nearest)];
  }
  return mesh;
}

}  // namespace beatsim::mesh
