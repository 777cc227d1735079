// mesh/surface.hpp
// Triangle surfaces as OpenMesh meshes: the boundary of a tet mesh, and the paper's 47-node
// surface (31 dots + 16 rim nodes, paper section 4.2) used for collision detection.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// Double-precision points: tracked nodes must stay exact to 1e-9 mm (OpenMesh defaults to float).
struct SurfaceTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<SurfaceTraits>;

struct Surface {
  TriMesh mesh;               // triangles, outward (counter-clockwise seen from outside)
  std::vector<int> node_ids;  // surface vertex i is tet-mesh node node_ids[i]
};

// The faces of the tets that belong to one tet only, oriented outward (the tets are positive).
// Quadratic tets: the corner triangles, or with split_quadratic each split into 4 through the
// mid-edge nodes. Throws std::invalid_argument if the boundary is not 2-manifold.
Surface boundary_surface(const TetMesh& mesh, bool split_quadratic = false);

// The paper's surface: the nodes of sets "dots" then "rim" (in that order), triangulated by the
// 2-D Delaunay triangulation of their (x, y) positions, normals towards +z (the cameras).
// Throws std::out_of_range if the mesh lacks those sets.
Surface paper_surface(const TetMesh& membrane);

// Signed volume enclosed by a closed surface, mm^3 (> 0 when its normals point outward).
double enclosed_volume(const TriMesh& surface);

}  // namespace beatsim::mesh
