// apps/reference/reference.hpp
// Reference solutions of the clamped membrane from CalculiX (quadratic hexahedra, linear or
// NLGEOM), independent of fem/: the force and tip deflection at each load level and the
// displacement field. The entry points: solve() runs (or reuses from the cache) one deck;
// shipped() returns the results committed in assets/reference without running anything.
//
//   ReferenceProblem p;                      // defaults: the paper's membrane, tip at the centre
//   p.levels = {0, 0.5, 1, ..., 5};          // depths, mm
//   p.nonlinear = true;
//   const ReferenceResult r = reference::solve(p);
//   r.rows[k].force_N;                       // N at depth p.levels[k]
//   r.surface_displacement(k, {15, 10});     // mm, world frame, top face
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/reference/calculix.hpp"
#include "apps/reference/half_disc_mesh.hpp"
#include "apps/reference/problem.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::reference {

struct LevelResult {
  double level = 0;              // the problem's level (depth mm or force N)
  double force_N = 0;            // total force of the tip on the membrane, pushing (>= 0)
  double tip_deflection_mm = 0;  // -uz of the top node under the load point
};

struct ReferenceResult {
  ReferenceProblem problem;
  std::string deck_hash;
  std::vector<LevelResult> rows;  // one per problem level, in order
  // The field (empty for shipped results): the half-disc mesh and, per row, the displacement of
  // every node in the mesh's local frame (#N by 3, mm).
  std::shared_ptr<const HalfDiscMesh> mesh;
  std::vector<Eigen::MatrixX3d> displacement;

  bool has_field() const { return mesh != nullptr && displacement.size() == rows.size(); }
  // Displacement (mm, world frame) of the top-face point at world (x, y), interpolated with the
  // top faces' 8-node serendipity functions. Needs has_field(); throws std::out_of_range for a
  // row or a point outside the disc.
  Eigen::Vector3d surface_displacement(std::size_t row, const Eigen::Vector2d& xy) const;
};

// The scene's membrane and tip radius as a problem (levels, load point and options left to the
// caller). Throws std::invalid_argument for a scene that is not a membrane.
ReferenceProblem membrane_problem(const mesh::Scene& scene);

// Writes the deck, runs CalculiX (or reuses the cache entry of the identical deck) and reads the
// result. Throws std::invalid_argument for a bad problem, CalculixError when CalculiX is missing,
// fails or does not converge.
ReferenceResult solve(const ReferenceProblem& problem, const RunOptions& options = {});

// The deck text and its hash, without solving.
std::string deck_text(const ReferenceProblem& problem);

// Folder of the shipped results (assets/reference of the source tree).
std::filesystem::path shipped_dir();

// The shipped result whose recorded deck hash equals the deck hash of this problem at the finest
// mesh level shipped (the problem's own mesh_level is not used; the result's problem says which),
// forces and tip deflections only; or nothing. Files are read once per process.
std::optional<ReferenceResult> shipped(const ReferenceProblem& problem,
                                       const std::filesystem::path& dir = shipped_dir());

// The result as CSV: comment lines "# ..." (the problem, "# deck_hash=<hash>"), then
// depth_mm,force_N,tip_deflection_mm (rigid tip) or force_level_N,force_N,tip_deflection_mm.
void write_csv(const ReferenceResult& result, const std::filesystem::path& file);
// Reads what write_csv writes. Throws std::invalid_argument naming the file and the line.
ReferenceResult read_csv(const std::filesystem::path& file);

// Displacements (mm, world frame) of top-face points at each row of a result, e.g. the scene's
// fiducial dots: what a twin renders without running CalculiX when shipped beside the forces.
struct PointDisplacements {
  std::string deck_hash;
  std::vector<double> levels;                  // the problem's levels
  std::vector<Eigen::Vector2d> points;         // rest positions x, y (mm)
  std::vector<Eigen::MatrixX3d> displacement;  // per level, #points by 3
};
// Needs has_field().
PointDisplacements point_displacements(const ReferenceResult& result,
                                       const std::vector<Eigen::Vector2d>& points);
// CSV "# deck_hash=<hash>", then depth_mm,point,x_mm,y_mm,ux_mm,uy_mm,uz_mm.
void write_points_csv(const PointDisplacements& points, const std::filesystem::path& file);
PointDisplacements read_points_csv(const std::filesystem::path& file);
// Like shipped(), for the *_dots.csv files.
std::optional<PointDisplacements> shipped_points(const ReferenceProblem& problem,
                                                 const std::filesystem::path& dir = shipped_dir());

// The full disc (the half model and its mirror image) as linear tetrahedra on the quadratic
// mesh's corner nodes, node set "top", with the world-frame displacement of each row.
// Needs has_field().
mesh::TetMesh full_disc(const ReferenceResult& result, std::vector<Eigen::MatrixX3d>& displacement);

}  // namespace beatsim::reference
