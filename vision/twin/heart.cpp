#include "vision/twin/heart.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::vision {
namespace {

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument("twin heart: " + field + ": " + problem);
}

double rest_height(const HeartPatchShape& s, double x, double y) {
  const double A = s.length / 2, B = s.width / 2;
  const double q = 1 - (x / A) * (x / A) - (y / B) * (y / B);
  return q > 0 ? s.dome_height * q : 0;
}

}  // namespace

HeartTexture::HeartTexture(const HeartPatchShape& shape, std::uint64_t seed) : shape_(shape) {
  require(std::isfinite(shape.length) && std::isfinite(shape.width) && shape.length > 0 && shape.width > 0 &&
              shape.length <= 400 && shape.width <= 400,
          "length/width", "must lie in (0, 400] mm");
  require(std::isfinite(shape.dome_height) && shape.dome_height >= 0, "dome_height", "must be non-negative");
  // The texture covers the patch and a margin of the flat base around it.
  const int W = static_cast<int>(std::ceil((shape.length + 20) / texel_));
  const int H = static_cast<int>(std::ceil((shape.width + 20) / texel_));
  cv::RNG rng(seed);
  // Foam: white noise at three cell sizes (0.25, 1, 4 mm), bicubically enlarged and summed.
  tex_ = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  const double cells[] = {0.25, 1.0, 4.0}, weights[] = {0.45, 0.35, 0.2};
  for (int k = 0; k < 3; ++k) {
    const int w = std::max(2, static_cast<int>(W * texel_ / cells[k])),
              h = std::max(2, static_cast<int>(H * texel_ / cells[k]));
    cv::Mat coarse(h, w, CV_32F), fine;
    rng.fill(coarse, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::resize(coarse, fine, tex_.size(), 0, 0, cv::INTER_CUBIC);
    tex_ += weights[k] * fine;
  }
  tex_ = 0.62 + 0.22 * tex_;  // light foam, albedo about 0.4..0.85
  // Vessels: smooth random walks that branch, drawn anti-aliased into a mask.
  cv::Mat vessels(H, W, CV_8U, cv::Scalar(0));
  std::mt19937_64 g(seed * 2654435761u + 1);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto to_px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() + shape.length / 2 + 10) / texel_ * 16)),
                     static_cast<int>(std::lround((p.y() + shape.width / 2 + 10) / texel_ * 16)));
  };
  const std::function<void(Eigen::Vector2d, double, double, int, double)> vessel =
      [&](Eigen::Vector2d p, double heading, double width_mm, int depth, double wander) {
        const double step = 0.5;  // mm
        double turn = 0;
        for (int i = 0; i < 220; ++i) {
          turn = 0.9 * turn + wander * u(g);
          heading += turn;
          const Eigen::Vector2d q = p + step * Eigen::Vector2d(std::cos(heading), std::sin(heading));
          const int thick = std::max(1, static_cast<int>(std::lround(width_mm / texel_)));
          cv::line(vessels, to_px(p), to_px(q), cv::Scalar(255), thick, cv::LINE_AA, 4);
          p = q;
          if (std::abs(p.x()) > shape.length / 2 + 8 || std::abs(p.y()) > shape.width / 2 + 8) return;
          if (depth < 2 && i % 60 == 30 && u(g) > -0.2)
            vessel(p, heading + (u(g) > 0 ? 0.7 : -0.7), 0.65 * width_mm, depth + 1, 0.03);
          width_mm = std::max(0.4, width_mm * 0.997);
        }
      };
  // One trunk through the centre (the feature the trajectory experiment tracks), then others.
  vessel(Eigen::Vector2d(-shape.length / 2 - 5, -0.08 * (shape.length / 2 + 5) - 2), 0.08, 1.6, 0, 0.002);
  for (int k = 0; k < 7; ++k)
    vessel(Eigen::Vector2d(shape.length / 2 * u(g), shape.width / 2 * u(g)), std::numbers::pi * u(g),
           0.8 + 0.6 * std::abs(u(g)), 1, 0.03);
  cv::Mat mask;
  vessels.convertTo(mask, CV_32F, 1.0 / 255);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), 0.15 / texel_);
  tex_ = tex_.mul(1 - 0.75 * mask);
}

float HeartTexture::albedo(const Eigen::Vector2d& uv) const {
  const double fx = (uv.x() + shape_.length / 2 + 10) / texel_ - 0.5;
  const double fy = (uv.y() + shape_.width / 2 + 10) / texel_ - 0.5;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= tex_.cols || y0 + 1 >= tex_.rows) return 0.2f;
  const float ax = static_cast<float>(fx - x0), ay = static_cast<float>(fy - y0);
  const float* r0 = tex_.ptr<float>(y0) + x0;
  const float* r1 = tex_.ptr<float>(y0 + 1) + x0;
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}

HeartSurface::HeartSurface(std::shared_ptr<const HeartTexture> texture, HeartState state)
    : tex_(std::move(texture)), state_(std::move(state)) {
  require(tex_ != nullptr, "texture", "is missing");
  require(state_.t.allFinite() && state_.R.allFinite() &&
              (state_.R.transpose() * state_.R - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
              state_.R.determinant() > 0,
          "pose", "R must be a rotation and t finite");
  if (state_.deformation)
    for (int j = -5; j <= 5; ++j)
      for (int i = -5; i <= 5; ++i) {
        const double x = i * tex_->shape().length / 10, y = j * tex_->shape().width / 10;
        require(state_.deformation(x, y).allFinite(), "deformation",
                "is not finite at (" + std::to_string(x) + ", " + std::to_string(y) + ") mm");
      }
}

Eigen::Vector3d HeartSurface::position(const Eigen::Vector2d& uv) const {
  Eigen::Vector3d p(uv.x(), uv.y(), rest_height(tex_->shape(), uv.x(), uv.y()));
  if (state_.deformation) p += state_.deformation(uv.x(), uv.y());
  return state_.R * p + state_.t;
}

bool HeartSurface::initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                                 double& s) const {
  const Eigen::Vector3d ol = state_.R.transpose() * (o - state_.t), dl = state_.R.transpose() * d;
  if (!(std::abs(dl.z()) > 1e-9)) return false;
  s = (tex_->shape().dome_height / 2 - ol.z()) / dl.z();  // mid-height plane of the dome
  if (!(s > 0)) return false;
  uv = (ol + s * dl).head<2>();
  return true;
}

float HeartSurface::albedo(const Eigen::Vector2d& uv) const {
  const HeartPatchShape& sh = tex_->shape();
  const double q = 1 - std::pow(2 * uv.x() / sh.length, 2) - std::pow(2 * uv.y() / sh.width, 2);
  // Off the patch: a dark drape (the foam texture dimmed), so the patch outline is visible.
  return q > 0 ? tex_->albedo(uv) : 0.3f * tex_->albedo(uv);
}

double PaperTrajectory::omega() const {
  require(std::isfinite(amplitude) && amplitude > 0, "trajectory amplitude", "must be positive (mm)");
  require(std::isfinite(speed) && speed > 0, "trajectory speed", "must be positive (mm/s)");
  // |dP/dth| = A sqrt(2 - sin 2th); mean over the loop by the midpoint rule.
  double mean = 0;
  constexpr int n = 64;  // smooth periodic integrand: the midpoint rule converges geometrically
  for (int i = 0; i < n; ++i) mean += std::sqrt(2 - std::sin(2 * (i + 0.5) * 2 * std::numbers::pi / n));
  return speed / (amplitude * mean / n);
}

Eigen::Vector3d PaperTrajectory::position(double t) const {
  const double th = omega() * t;
  return amplitude * Eigen::Vector3d(std::cos(th), std::sin(th), std::cos(th) + std::sin(th));
}

HeartState BeatingMotion::state(const HeartPatchShape& shape, double t) const {
  require(
      std::isfinite(heart_rate) && heart_rate > 0 && std::isfinite(respiration_rate) && respiration_rate > 0,
      "beating rates", "must be positive (Hz)");
  require(std::isfinite(beat_amplitude) && std::isfinite(beat_lift) && std::isfinite(respiration_amplitude),
          "beating amplitudes", "must be finite (mm)");
  const double w = 2 * std::numbers::pi * heart_rate * t;
  // Cardiac waveform in [0, 1]: fundamental and two harmonics (a sharp systole, slow diastole).
  const double raw = std::sin(w) + 0.45 * std::sin(2 * w + 0.9) + 0.15 * std::sin(3 * w + 2.1);
  const double beat = 0.5 + raw / 3.2;
  const double breath = std::sin(2 * std::numbers::pi * respiration_rate * t);
  HeartState s;
  s.t = respiration_amplitude * breath * Eigen::Vector3d(0.3, 0.2, 1).normalized() +
        Eigen::Vector3d(0, 0, beat_lift * beat);
  const double A = shape.length / 2, B = shape.width / 2, amp = beat_amplitude * beat;
  s.deformation = [A, B, amp](double x, double y) {
    const double q = 1 - (x / A) * (x / A) - (y / B) * (y / B);
    // A bulge normal to the base, with a slight in-plane twist (contraction).
    return q > 0 ? Eigen::Vector3d(-0.04 * amp * y / B * q, 0.04 * amp * x / A * q, amp * q * q)
                 : Eigen::Vector3d::Zero();
  };
  return s;
}

}  // namespace beatsim::vision
