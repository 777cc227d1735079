// mesh/surface.cpp
#include "mesh/surface.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "mesh/delaunay_2d.hpp"

namespace beatsim::mesh {
namespace {

// Faces of a positive tet, outward: the face opposite corner k, counter-clockwise from outside.
constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// Column of the mid-edge node of corners (i, j) in VTK_QUADRATIC_TETRA order (tet_mesh.hpp).
int mid_column(int i, int j) {
  static constexpr int kMid[4][4] = {{-1, 4, 6, 7}, {4, -1, 5, 8}, {6, 5, -1, 9}, {7, 8, 9, -1}};
  return kMid[i][j];
}

struct FaceKey {
  std::array<int, 3> sorted;
  int tet;
  int face;
};

}  // namespace

Surface boundary_surface(const TetMesh& mesh, bool split_quadratic) {
  std::vector<FaceKey> keys;
  keys.reserve(static_cast<std::size_t>(mesh.tet_count()) * 4);
  for (int t = 0; t < mesh.tet_count(); ++t)
    for (int f = 0; f < 4; ++f) {
      std::array<int, 3> v{mesh.tets(t, kFaces[f][0]), mesh.tets(t, kFaces[f][1]),
                           mesh.tets(t, kFaces[f][2])};
      std::sort(v.begin(), v.end());
      keys.push_back({v, t, f});
    }
  std::sort(keys.begin(), keys.end(), [](const FaceKey& a, const FaceKey& b) { return a.sorted < b.sorted; });

  std::vector<std::array<int, 3>> tris;  // node ids
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
    if (j - i > 2)
      throw std::invalid_argument("boundary_surface: a face is shared by more than two tets (invalid mesh)");
    if (j - i == 1) {
      const int t = keys[i].tet;
      const int* c = kFaces[keys[i].face];
      if (split_quadratic && mesh.order() == 2) {
        const int a = mesh.tets(t, c[0]), b = mesh.tets(t, c[1]), d = mesh.tets(t, c[2]);
        const int ab = mesh.tets(t, mid_column(c[0], c[1])), bd = mesh.tets(t, mid_column(c[1], c[2])),
                  da = mesh.tets(t, mid_column(c[2], c[0]));
        tris.push_back({a, ab, da});
        tris.push_back({ab, b, bd});
        tris.push_back({da, bd, d});
        tris.push_back({ab, bd, da});
      } else {
        tris.push_back({mesh.tets(t, c[0]), mesh.tets(t, c[1]), mesh.tets(t, c[2])});
      }
    }
    i = j;
  }

  Surface s;
  std::vector<int> vertex_of(static_cast<std::size_t>(mesh.node_count()), -1);
  std::vector<TriMesh::VertexHandle> handles;
  for (const auto& tri : tris)
    for (int id : tri)
      if (vertex_of[static_cast<std::size_t>(id)] < 0) {
        vertex_of[static_cast<std::size_t>(id)] = static_cast<int>(s.node_ids.size());
        s.node_ids.push_back(id);
        handles.push_back(
            s.mesh.add_vertex(TriMesh::Point(mesh.nodes(id, 0), mesh.nodes(id, 1), mesh.nodes(id, 2))));
      }
  for (const auto& tri : tris) {
    const auto fh =
        s.mesh.add_face(handles[static_cast<std::size_t>(vertex_of[static_cast<std::size_t>(tri[0])])],
                        handles[static_cast<std::size_t>(vertex_of[static_cast<std::size_t>(tri[1])])],
                        handles[static_cast<std::size_t>(vertex_of[static_cast<std::size_t>(tri[2])])]);
    if (!fh.is_valid())
      throw std::invalid_argument("boundary_surface: the boundary is not 2-manifold at nodes " +
                                  std::to_string(tri[0]) + ", " + std::to_string(tri[1]) + ", " +
                                  std::to_string(tri[2]));
  }
  return s;
}

Surface paper_surface(const TetMesh& membrane) {
  Surface s;
  for (int id : membrane.set("dots")) s.node_ids.push_back(id);
  for (int id : membrane.set("rim")) s.node_ids.push_back(id);
  std::vector<Eigen::Vector2d> xy;
  std::vector<TriMesh::VertexHandle> handles;
  for (int id : s.node_ids) {
    xy.emplace_back(membrane.nodes(id, 0), membrane.nodes(id, 1));
    handles.push_back(s.mesh.add_vertex(
        TriMesh::Point(membrane.nodes(id, 0), membrane.nodes(id, 1), membrane.nodes(id, 2))));
  }
  const Eigen::MatrixX3i tris = delaunay_2d(xy);  // counter-clockwise in (x, y): normals +z
  for (int f = 0; f < tris.rows(); ++f)
    if (!s.mesh
             .add_face(handles[static_cast<std::size_t>(tris(f, 0))],
                       handles[static_cast<std::size_t>(tris(f, 1))],
                       handles[static_cast<std::size_t>(tris(f, 2))])
             .is_valid())
      throw std::logic_error("paper_surface: the Delaunay triangles do not form a manifold");
  return s;
}

double enclosed_volume(const TriMesh& surface) {
  double v = 0;  // divergence theorem: sum of det[p0, p1, p2] / 6 over the faces
  for (const auto fh : surface.faces()) {
    auto it = surface.cfv_iter(fh);
    const TriMesh::Point p0 = surface.point(*it++), p1 = surface.point(*it++), p2 = surface.point(*it);
    v += OpenMesh::dot(p0, OpenMesh::cross(p1, p2)) / 6.0;
  }
  return v;
}

}  // namespace beatsim::mesh
