// vision/twin/membrane.hpp
// The dotted membrane for the digital twin: a light rubber disc of radius a at z = 0, deformed by
// a displacement field given as a callable, with dark dots painted in material coordinates (so
// they stretch and move with the rubber), inside a dark clamping ring on a grey background.
// The field must come from a model independent of the estimator under test (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "vision/twin/renderer.hpp"

namespace beatsim::vision {

// Material point (x, y) of the rest disc (mm) -> its displacement (mm, world axes). Must be pure
// (called from several threads) and finite; zero at the clamped rim for a seamless image.
using DisplacementField = std::function<Eigen::Vector3d(double x, double y)>;

struct TwinMembrane {
  double radius = 39.0;               // a, mm
  std::vector<Eigen::Vector2d> dots;  // rest centres (mm), dot-id order
  double dot_diameter = 3.0;          // mm
  DisplacementField displacement;     // empty: the flat rest state
  double ring_width = 12.0;           // mm, the dark clamping ring outside the disc
  float rubber_albedo = 0.85f;
  float dot_albedo = 0.08f;
  float ring_albedo = 0.25f;
  float background_albedo = 0.55f;
};

class MembraneSurface final : public TwinSurface {
 public:
  // Checks the membrane (dots inside the disc and apart, a finite field on a grid and at every
  // dot); throws std::invalid_argument naming the field.
  explicit MembraneSurface(TwinMembrane membrane);
  Eigen::Vector3d position(const Eigen::Vector2d& uv) const override;
  bool initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                     double& s) const override;
  float albedo(const Eigen::Vector2d& uv) const override;
  float background() const override { return m_.background_albedo; }

  // World positions of the dot centres (material centre moved by the field), dot-id order.
  std::vector<Eigen::Vector3d> dot_positions() const;
  const TwinMembrane& membrane() const { return m_; }

 private:
  TwinMembrane m_;
  double cell_ = 1;                     // bucket size of the dot lookup grid (mm)
  int cells_ = 1;                       // per side, covering [-a, a]^2
  std::vector<std::vector<int>> grid_;  // dot ids overlapping each cell
};

}  // namespace beatsim::vision
