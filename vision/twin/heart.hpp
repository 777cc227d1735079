// vision/twin/heart.hpp
// The textured foam heart patch for the digital twin (paper 5.2): the cap of an ellipsoid,
// z = h (1 - (x/A)^2 - (y/B)^2) over the ellipse of semi-axes A = length/2, B = width/2, with a
// procedural foam texture crossed by vessel-like dark curves (detail for SSD tracking), moved
// rigidly by a trajectory and/or deformed by a callable. Also the paper's trajectory and a
// pulsatile beating motion.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>

#include "vision/twin/renderer.hpp"

namespace beatsim::vision {

struct HeartPatchShape {
  double length = 80.0;       // mm, along x
  double width = 60.0;        // mm, along y
  double dome_height = 15.0;  // h, mm
};

// The procedural texture, generated once (0.05 mm texels) and sampled bilinearly: foam noise at
// three scales times dark vessels (random smooth branching curves, 0.4..1.6 mm wide), one of
// which always runs through the patch centre. Deterministic in the seed.
class HeartTexture {
 public:
  HeartTexture(const HeartPatchShape& shape, std::uint64_t seed = 7);
  float albedo(const Eigen::Vector2d& uv) const;  // uv: material (x, y) of the rest patch, mm
  const HeartPatchShape& shape() const { return shape_; }

 private:
  HeartPatchShape shape_;
  double texel_ = 0.05;  // mm
  cv::Mat tex_;          // CV_32F, rows along y
};

// Material point (x, y) of the patch -> displacement in the patch frame (mm); pure and finite.
using PatchDeformation = std::function<Eigen::Vector3d(double x, double y)>;

// Where the patch is in one frame: world from patch, plus an optional deformation.
struct HeartState {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  // mm
  PatchDeformation deformation;                 // empty: rigid
};

class HeartSurface final : public TwinSurface {
 public:
  HeartSurface(std::shared_ptr<const HeartTexture> texture, HeartState state);  // throws on bad state
  Eigen::Vector3d position(const Eigen::Vector2d& uv) const override;
  bool initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                     double& s) const override;
  float albedo(const Eigen::Vector2d& uv) const override;
  float background() const override { return 0.2f; }

 private:
  std::shared_ptr<const HeartTexture> tex_;
  HeartState state_;
};

// The paper's trajectory (5.2): x = A cos th, y = A sin th, z = A (cos th + sin th), mm, with
// th = omega t chosen so the mean speed along the closed loop is `speed` (mm/s).
struct PaperTrajectory {
  double amplitude = 10.0;  // A, mm
  double speed = 50.0;      // mm/s, mean over the loop
  double omega() const;     // rad/s
  double period() const { return 2 * 3.14159265358979323846 / omega(); }
  Eigen::Vector3d position(double t) const;
};

// A pulsatile beating heart: the patch rises and bulges with a cardiac waveform (fundamental
// `heart_rate` plus two harmonics) and drifts with respiration; surface motion up to about
// beat_amplitude + respiration_amplitude.
struct BeatingMotion {
  double heart_rate = 1.2;             // Hz
  double respiration_rate = 0.25;      // Hz
  double beat_amplitude = 4.0;         // mm, peak bulge at the patch centre (normal)
  double beat_lift = 2.0;              // mm, rigid rise with each beat
  double respiration_amplitude = 5.0;  // mm, rigid drift along (0.3, 0.2, 1)
  HeartState state(const HeartPatchShape& shape, double t) const;
};

}  // namespace beatsim::vision
