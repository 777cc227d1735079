// fem/top_face_grid.hpp
// A displacement field on the membrane's top face (rest plane z = 0) resampled on a regular grid,
// for callers that look it up millions of times (the digital twin's ray caster): each grid point
// takes the element interpolation of the top-face triangle above it (3-node or 6-node shape
// functions), and lookups are bilinear between grid points.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace beatsim::fem {

class TopFaceGrid {
 public:
  // mesh: with node set `face_set` (default "top") lying in the plane z = 0; u: 3N (mm), node-major.
  // The grid covers [-half_extent, half_extent]^2 at `spacing` (mm); points outside the face are 0.
  // Throws std::invalid_argument for a bad size or a set that forms no face.
  TopFaceGrid(const mesh::TetMesh& mesh, const Eigen::VectorXd& u, double half_extent, double spacing,
              const std::string& face_set = "top");

  // Displacement (mm) at (x, y), bilinear; zero outside the grid.
  Eigen::Vector3d operator()(double x, double y) const;

  int covered_points() const { return covered_; }

 private:
  double h_, spacing_;
  int n_;
  int covered_ = 0;
  std::vector<Eigen::Vector3f> values_;  // n_ by n_, row-major (y then x)
};

}  // namespace beatsim::fem
