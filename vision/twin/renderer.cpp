#include "vision/twin/renderer.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "vision/twin/camera.hpp"

namespace beatsim::vision {
namespace {

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument("twin: " + field + ": " + problem);
}

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0; }

// Solves P(u, v) = o + s d for one ray after another along a row of samples. Neighbouring
// samples are 0.1 mm apart on the surface, so the previous solution is an excellent start and
// the previous Jacobian [P_u P_v -d] stays valid: chord steps (one surface evaluation each)
// converge in two or three; a fresh forward-difference Jacobian (full Newton) is taken every few
// samples and whenever the chord steps stall (dot edges do not matter: albedo is not geometry,
// but the clamped rim is a kink of the field).
class RaySolver {
 public:
  explicit RaySolver(const TwinSurface& surface) : surface_(surface) {}
  void reset() { warm_ = false; }

  // True with the material point uv, the world point P and a (non-unit) normal on a hit.
  bool solve(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv, Eigen::Vector3d& P,
             Eigen::Vector3d& normal) {
    if (warm_ && ++age_ < 8 && chord(o, d)) return finish(uv, P, normal);
    if (warm_ && newton(o, d)) return finish(uv, P, normal);
    warm_ = surface_.initial_guess(o, d, uv_, s_) && newton(o, d);
    return warm_ && finish(uv, P, normal);
  }

 private:
  bool finish(Eigen::Vector2d& uv, Eigen::Vector3d& P, Eigen::Vector3d& normal) const {
    uv = uv_;
    P = P_;
    normal = Pu_.cross(Pv_);
    return s_ > 0 && normal.squaredNorm() > 0;
  }
  bool chord(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    // The cached Jacobian was built for the previous ray; only its last column changes.
    Eigen::Matrix3d J;
    J << Pu_, Pv_, -d;
    const Eigen::Matrix3d Jinv = J.inverse();
    for (int it = 0; it < 5; ++it) {
      P_ = surface_.position(uv_);
      const Eigen::Vector3d step = -(Jinv * (P_ - o - s_ * d));
      if (!step.allFinite()) return false;
      uv_ += step.head<2>();
      s_ += step(2);
      if (step.squaredNorm() < kTol * kTol) {
        P_ = o + s_ * d;  // on the ray, within kTol of the surface
        return true;
      }
    }
    return false;
  }
  bool newton(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    constexpr double h = 1e-4;  // mm
    age_ = 0;
    for (int it = 0; it < 12; ++it) {
      P_ = surface_.position(uv_);
      Pu_ = (surface_.position(uv_ + Eigen::Vector2d(h, 0)) - P_) / h;
      Pv_ = (surface_.position(uv_ + Eigen::Vector2d(0, h)) - P_) / h;
      Eigen::Matrix3d J;
      J << Pu_, Pv_, -d;
      const Eigen::Vector3d step = J.partialPivLu().solve(-(P_ - o - s_ * d));
      if (!step.allFinite()) return false;
      uv_ += step.head<2>();
      s_ += step(2);
      if (step.squaredNorm() < kTol * kTol) {
        P_ = o + s_ * d;
        return std::isfinite(s_);
      }
    }
    return false;
  }

  static constexpr double kTol = 1e-6;  // mm
  const TwinSurface& surface_;
  bool warm_ = false;
  int age_ = 0;
  Eigen::Vector2d uv_ = Eigen::Vector2d::Zero();
  double s_ = 0;
  Eigen::Vector3d P_, Pu_, Pv_;
};

}  // namespace

void validate_imaging(const Imaging& m) {
  require(m.supersample >= 1 && m.supersample <= 8, "supersample",
          "must lie in 1..8 samples per pixel side, got " + std::to_string(m.supersample));
  require(finite_nonneg(m.blur_sigma) && m.blur_sigma <= 10, "blur_sigma", "must lie in [0, 10] px");
  require(finite_nonneg(m.noise_sigma) && m.noise_sigma <= 64, "noise_sigma",
          "must lie in [0, 64] grey levels");
  require(std::isfinite(m.exposure) && m.exposure > 0, "exposure", "must be positive");
  require(finite_nonneg(m.ambient) && finite_nonneg(m.diffuse) && m.ambient + m.diffuse > 0,
          "ambient/diffuse", "must be non-negative and not both zero");
  require(m.light.allFinite(), "light", "must be finite (mm)");
}

void validate_lighting(const Lighting& l) {
  require(std::isfinite(l.gain) && l.gain > 0 && l.gain < 10, "lighting gain", "must lie in (0, 10)");
  require(std::isfinite(l.offset) && std::abs(l.offset) <= 255, "lighting offset",
          "must lie in [-255, 255] grey levels");
  require(std::isfinite(l.gradient_x) && std::isfinite(l.gradient_y) && std::abs(l.gradient_x) <= 255 &&
              std::abs(l.gradient_y) <= 255,
          "lighting gradient", "must lie in [-255, 255] grey levels");
}

Lighting jittered_lighting(double amount, std::uint64_t seed) {
  require(std::isfinite(amount) && amount >= 0 && amount <= 0.5, "lighting jitter", "must lie in [0, 0.5]");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Lighting l;
  l.gain = 1 + amount * u(rng);
  l.offset = 100 * amount * u(rng);
  l.gradient_x = 200 * amount * u(rng);
  l.gradient_y = 200 * amount * u(rng);
  return l;
}

TwinRenderer::TwinRenderer(const StereoRig& rig, const Imaging& imaging) : rig_(rig), imaging_(imaging) {
  validate_imaging(imaging);
  require(rig.image_width > 0 && rig.image_height > 0, "rig", "image size must be positive");
  require(rig.R.allFinite() && rig.T.allFinite() && rig.R_wl.allFinite() && rig.t_wl.allFinite() &&
              rig.left.K.allFinite() && rig.right.K.allFinite() && rig.left.D.allFinite() &&
              rig.right.D.allFinite(),
          "rig", "has non-finite entries");
  require(rig.left.K(0, 0) > 0 && rig.left.K(1, 1) > 0 && rig.right.K(0, 0) > 0 && rig.right.K(1, 1) > 0,
          "rig", "focal lengths must be positive");
  const int n = imaging.supersample;
  const int W = rig.image_width * n, H = rig.image_height * n;
  const auto tabulate = [&](const Camera& cam, const CameraPose& pose, View& view) {
    view.centre = pose.centre;
    view.rays.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
    cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
      for (int j = rows.start; j < rows.end; ++j)
        for (int i = 0; i < W; ++i) {
          // Sample centres within pixel (i / n, j / n); pixel centres at integer coordinates.
          const Eigen::Vector2d px((i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5);
          const auto ray = pixel_ray(cam, px);
          view.rays[static_cast<std::size_t>(j) * W + i] =
              ray ? Eigen::Vector3f((pose.R_wc * *ray).cast<float>())
                  : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
        }
    });
  };
  tabulate(rig.left, left_pose(rig), left_);
  tabulate(rig.right, right_pose(rig), right_);
}

cv::Mat TwinRenderer::radiance(const TwinSurface& surface, bool right_camera) const {
  const View& view = right_camera ? right_ : left_;
  const int n = imaging_.supersample;
  const int W = rig_.image_width * n, H = rig_.image_height * n;
  cv::Mat fine(H, W, CV_32F);
  const double bg = static_cast<double>(surface.background()) * imaging_.ambient * imaging_.exposure;
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      float* out = fine.ptr<float>(j);
      RaySolver solver(surface);
      Eigen::Vector2d uv;
      for (int i = 0; i < W; ++i) {
        const Eigen::Vector3f& rf = view.rays[static_cast<std::size_t>(j) * W + i];
        out[i] = static_cast<float>(bg);
        if (!rf.allFinite()) {
          solver.reset();
          continue;
        }
        const Eigen::Vector3d d = rf.cast<double>();
        Eigen::Vector3d P, normal;
        if (!solver.solve(view.centre, d, uv, P, normal)) continue;
        // Lambert under a point light, the normal turned to face the camera.
        normal.normalize();
        if (normal.dot(view.centre - P) < 0) normal = -normal;
        const double lambert = std::max(0.0, normal.dot((imaging_.light - P).normalized()));
        out[i] = static_cast<float>(static_cast<double>(surface.albedo(uv)) *
                                    (imaging_.ambient + imaging_.diffuse * lambert) * imaging_.exposure);
      }
    }
  });
  if (n == 1) return fine;
  cv::Mat px;
  cv::resize(fine, px, cv::Size(rig_.image_width, rig_.image_height), 0, 0, cv::INTER_AREA);  // box mean
  return px;
}

cv::Mat TwinRenderer::finish(const cv::Mat& radiance, const Lighting& l, std::uint64_t seed) const {
  validate_lighting(l);
  cv::Mat g(radiance.size(), CV_32F);
  const double W = radiance.cols, H = radiance.rows;
  for (int y = 0; y < radiance.rows; ++y) {
    const float* in = radiance.ptr<float>(y);
    float* out = g.ptr<float>(y);
    const double gy = l.offset + l.gradient_y * (y / H - 0.5);
    for (int x = 0; x < radiance.cols; ++x)
      out[x] = static_cast<float>(l.gain * static_cast<double>(in[x]) + gy + l.gradient_x * (x / W - 0.5));
  }
  if (imaging_.blur_sigma > 0) cv::GaussianBlur(g, g, cv::Size(0, 0), imaging_.blur_sigma);
  if (imaging_.noise_sigma > 0) {
    cv::Mat noise(g.size(), CV_32F);
    cv::RNG rng(seed ^ 0x9E3779B97F4A7C15ull);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, imaging_.noise_sigma);
    g += noise;
  }
  cv::Mat out;
  g.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

StereoImages TwinRenderer::render(const TwinSurface& surface, std::uint64_t seed, const Lighting& left,
                                  const Lighting& right) const {
  validate_lighting(left);
  validate_lighting(right);
  StereoImages out;
  out.left = finish(radiance(surface, false), left, 2 * seed);
  out.right = finish(radiance(surface, true), right, 2 * seed + 1);
  return out;
}

}  // namespace beatsim::vision
