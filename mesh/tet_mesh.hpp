// mesh/tet_mesh.hpp
// The tetrahedral mesh every later stage shares: nodes, elements and named node sets.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace beatsim::mesh {

struct TetMesh {
  // #N by 3 node positions, mm, world frame (membrane rest plane z = 0, z towards the cameras).
  Eigen::MatrixX3d nodes;
  // #T by 4 (linear) or #T by 10 (quadratic) node ids. Corners are positively oriented
  // (det[x1-x0, x2-x0, x3-x0] > 0). Quadratic elements follow VTK_QUADRATIC_TETRA order: the four
  // corners, then the mid-edge nodes of edges (0,1), (1,2), (0,2), (0,3), (1,3), (2,3).
  Eigen::MatrixXi tets;
  // Named node sets. Membrane: "rim" (the paper's 16 fixed top-rim nodes), "clamp" (every node on
  // the cylindrical rim face), "dots" (the fiducial dots, in dot-id order: entry i is dot i),
  // "top", "bottom", "indenter" (top nodes under the tip at the centre). Heart patch: "tracked"
  // (surface points in grid order), "base" (fixed), "top".
  std::map<std::string, std::vector<int>> node_sets;

  int order() const { return tets.cols() == 10 ? 2 : 1; }
  int node_count() const { return static_cast<int>(nodes.rows()); }
  int tet_count() const { return static_cast<int>(tets.rows()); }
  // The named set; throws std::out_of_range naming it when absent.
  const std::vector<int>& set(const std::string& name) const;
};

}  // namespace beatsim::mesh
