// fem/estimation.hpp
// Per-frame force estimation on the membrane from tracked node displacements, both estimators
// side by side:
//   force_fem: the vision-driven solve (tracked displacements as Dirichlet conditions), the total
//     reaction of the tracked nodes along -z;
//   force_fem_regularised and the load location: the regularised estimator (fem/force_estimator.hpp);
//   force_roark: eq. 4.2 inverted at the located load from the most deflected tracked node
//     (eq. 4.1 when the load is at that node).
// Flagged frames (fem/vision_driven.hpp) repeat the last good values and carry the reason; a jump
// that persists for reanchor_frames consistent frames is accepted there (re-anchored), so one
// bad jump does not flag every later frame.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fem/force_estimator.hpp"
#include "fem/vision_driven.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::fem {

struct EstimateOptions {
  VisionDrivenOptions vision;
  ForceEstimatorOptions regularised;
  double candidate_margin = 3.0;  // mm: load candidates are top nodes with r < radius - margin
};

struct EstimateRow {
  int frame = 0;
  bool ok = true;
  bool reanchored = false;  // a jump that persisted was accepted here (VisionDrivenOptions::reanchor_frames)
  std::string flag;
  double force_fem = 0, force_fem_regularised = 0, force_roark = 0;  // N, along -z
  Eigen::Vector2d load = Eigen::Vector2d::Zero();                    // mm
};

class MembraneEstimator {
 public:
  // tracked: mesh node ids (free, not on the clamp). Throws std::invalid_argument naming a bad node.
  MembraneEstimator(const mesh::Scene& scene, const mesh::TetMesh& mesh, const std::vector<int>& tracked,
                    EstimateOptions options = {});
  ~MembraneEstimator();
  EstimateRow frame(int index, const Eigen::MatrixX3d& d, const std::vector<std::uint8_t>& valid);

 private:
  Plate plate_;
  Eigen::MatrixX2d tracked_xy_;
  std::unique_ptr<VisionDrivenSolver> vision_;
  std::unique_ptr<FemModel> clamped_;
  std::unique_ptr<ForceEstimator> regularised_;
  EstimateRow last_;
};

}  // namespace beatsim::fem
