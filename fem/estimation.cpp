#include "fem/estimation.hpp"

#include <stdexcept>
#include <string>

namespace beatsim::fem {

MembraneEstimator::MembraneEstimator(const mesh::Scene& scene, const mesh::TetMesh& mesh,
                                     const std::vector<int>& tracked, EstimateOptions options)
    : plate_{scene.material.E, scene.material.nu, scene.membrane.radius, scene.membrane.thickness} {
  const auto& clamp = mesh.node_sets.at("clamp");
  std::vector<char> clamped(static_cast<std::size_t>(mesh.node_count()), 0);
  for (int n : clamp) clamped[static_cast<std::size_t>(n)] = 1;
  tracked_xy_.resize(static_cast<Eigen::Index>(tracked.size()), 2);
  for (std::size_t k = 0; k < tracked.size(); ++k) {
    const int n = tracked[k];
    if (n < 0 || n >= mesh.node_count())
      throw std::invalid_argument("tracks: node " + std::to_string(n) +
                                  " is not a node of the scene's mesh (" + std::to_string(mesh.node_count()) +
                                  " nodes)");
    if (clamped[static_cast<std::size_t>(n)])
      throw std::invalid_argument("tracks: node " + std::to_string(n) + " lies on the clamped rim");
    tracked_xy_.row(static_cast<Eigen::Index>(k)) = mesh.nodes.row(n).head<2>();
  }
  vision_ = std::make_unique<VisionDrivenSolver>(mesh, scene.material, clamp, tracked, options.vision);
  clamped_ = std::make_unique<FemModel>(mesh, scene.material, Constraints{}.clamp(clamp));
  std::vector<int> candidates;
  for (int n : mesh.node_sets.at("top"))
    if (mesh.nodes.row(n).head<2>().norm() < plate_.radius - options.candidate_margin)
      candidates.push_back(n);
  regularised_ = std::make_unique<ForceEstimator>(*clamped_, tracked, candidates, options.regularised);
}

MembraneEstimator::~MembraneEstimator() = default;

EstimateRow MembraneEstimator::frame(int index, const Eigen::MatrixX3d& d,
                                     const std::vector<std::uint8_t>& valid) {
  const VisionFrame& v = vision_->frame(d, valid);
  if (!v.ok) {
    EstimateRow r = last_;
    r.frame = index;
    r.ok = false;
    r.flag = v.flag;
    return r;
  }
  const ForceEstimate e = regularised_->estimate(d, valid);
  EstimateRow r;
  r.frame = index;
  r.force_fem = -v.total_force.z();
  r.reanchored = v.reanchored;
  if (e.ok) {
    r.force_fem_regularised = e.force;
    r.load = e.location;
    r.force_roark = roark_force_from_tracks(tracked_xy_, d, valid, e.location, plate_);
  } else {
    r.ok = false;
    r.flag = "regularised estimate failed";
    r.force_fem_regularised = last_.force_fem_regularised;
    r.load = last_.load;
    r.force_roark = last_.force_roark;
  }
  last_ = r;
  return r;
}

}  // namespace beatsim::fem
