// mesh/membrane.hpp
// The paper's clamped membrane (section 5.1) as a tetrahedral mesh.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// A disc of radius a and thickness t (top face z = 0, bottom z = -t), the rim a polygon whose
// vertices lie on the circle r = a. The top face carries as exact vertices: the fiducial dots
// (scene.membrane.dots), the rim_nodes rim nodes (evenly spaced on the top rim circle, angle 0
// first) and, around every tip centre (mm, top-face plane), a polygon inscribed in the circle of
// radius mesh.indenter_radius (>= 12 sides, finer than the edge length) with a vertex at the
// centre. TetGen (radius-edge bound mesh.radius_edge_ratio, edge length mesh.edge_length /
// 2^mesh.refine, -m sizing) triangulates the top face; the slab under it is `layers` equal layers
// of prisms (0: membrane_layers), each split into three tets. Element order mesh.order
// (quadratic mid-edge nodes at straight-edge midpoints, so on the rim they lie on the polygon's
// chords, not on the circle).
// Node sets: "rim", "clamp" (every node on the side wall), "dots" (dot-id order), "top",
// "bottom", "tip0", "tip1", ... (top nodes in tip k's polygon) and "indenter" (the tip nearest
// the centre). A tip centre closer than a third of the tip polygon's side to a dot reuses the dot
// as its centre vertex; the tip polygon is turned so that a vertex falls on a dot near its circle
// (a second such dot, between vertices, is refused).
// Throws SceneError for a tip circle crossing the rim or another tip, a dot on the rim of a tip
// patch that cannot be made a vertex, or a bad size.
TetMesh make_membrane_mesh(const Scene& scene,
                           const std::vector<Eigen::Vector2d>& tip_centres = {Eigen::Vector2d::Zero()},
                           int layers = 0);

// Element layers through the thickness by default: thickness / edge length, rounded, at least 1
// (keeps the split prisms' radius-edge ratio near the top triangles').
int membrane_layers(const Scene& scene);

// The number of segments of the rim polygon the membrane mesher uses for this scene: the
// smallest multiple of rim_nodes whose segments are no longer than the edge length.
int membrane_rim_segments(const Scene& scene);

}  // namespace beatsim::mesh
