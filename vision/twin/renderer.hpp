// vision/twin/renderer.hpp
// The digital twin's renderer: stereo image pairs of a scene surface with exact ground truth,
// by ray casting through the distorted pinhole model (vision/twin/camera.hpp). For every
// sub-pixel sample the pixel is undistorted to a ray, the ray meets the surface (a parametric
// height field, solved by a few Newton steps warm-started from the neighbouring sample), and the
// material point is shaded (albedo times Lambert). Samples are averaged (anti-aliasing), then
// lighting changes, optical blur and sensor noise are applied and the image quantised to 8 bits.
//
// Scenes (vision/twin/membrane.hpp, chessboard.hpp, heart.hpp) are plain values: the twin
// knows no mesh or fem, so deformations come in as callables.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "vision/rig.hpp"

namespace beatsim::vision {

// How the cameras see: fixed for a sequence.
struct Imaging {
  int supersample = 3;                  // n x n samples per pixel (1..8)
  double blur_sigma = 0.5;              // px, Gaussian optical blur after sampling (0: none)
  double noise_sigma = 1.0;             // grey levels of 255, Gaussian sensor noise (0: none)
  double exposure = 255.0;              // grey level of a white surface under full light
  double ambient = 0.35;                // share of light that does not depend on the normal
  double diffuse = 0.65;                // share of the point light (Lambert)
  Eigen::Vector3d light{60, -90, 380};  // mm, world position of the point light
};

// Per frame and camera lighting change, applied to grey levels g (0..255) at pixel (x, y):
//   g' = gain g + offset + gradient_x (x / W - 1/2) + gradient_y (y / H - 1/2).
struct Lighting {
  double gain = 1.0;
  double offset = 0.0;      // grey levels
  double gradient_x = 0.0;  // grey levels across the image width
  double gradient_y = 0.0;  // grey levels across the image height
};

// Throw std::invalid_argument naming the field.
void validate_imaging(const Imaging& imaging);
void validate_lighting(const Lighting& lighting);

// A random lighting change of relative size `amount` (0: none; 0.1: gain 1 +- 0.1, offset
// +- 10 grey levels, gradients +- 20 grey levels), reproducible from the seed.
Lighting jittered_lighting(double amount, std::uint64_t seed);

// A surface to ray-cast: material coordinates uv (mm) to world points. Implementations must be
// safe to call from several threads at once (pure functions of uv).
class TwinSurface {
 public:
  virtual ~TwinSurface() = default;
  virtual Eigen::Vector3d position(const Eigen::Vector2d& uv) const = 0;
  // A starting point for Newton: where the ray o + s d meets the undeformed base (false: misses).
  virtual bool initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                             double& s) const = 0;
  virtual float albedo(const Eigen::Vector2d& uv) const = 0;  // 0..1 reflectance
  virtual float background() const = 0;                       // seen where a ray misses the surface
};

struct StereoImages {
  cv::Mat left, right;  // CV_8UC1, rig image size
};

// Built once per rig and imaging (the viewing rays of every sample are tabulated), then renders
// any number of frames; render() is const and allocates only its output.
class TwinRenderer {
 public:
  TwinRenderer(const StereoRig& rig, const Imaging& imaging);
  // `seed` drives the sensor noise of this frame (left and right differ).
  StereoImages render(const TwinSurface& surface, std::uint64_t seed, const Lighting& left = {},
                      const Lighting& right = {}) const;
  // The noiseless, unblurred mean radiance per pixel (CV_32F, exposure units) of one camera.
  cv::Mat radiance(const TwinSurface& surface, bool right_camera) const;

  const StereoRig& rig() const { return rig_; }
  const Imaging& imaging() const { return imaging_; }

 private:
  struct View {
    Eigen::Vector3d centre;
    std::vector<Eigen::Vector3f> rays;  // world directions, one per sample, row-major; NaN: none
  };
  cv::Mat finish(const cv::Mat& radiance, const Lighting& lighting, std::uint64_t seed) const;

  StereoRig rig_;
  Imaging imaging_;
  View left_, right_;
};

}  // namespace beatsim::vision
