#include "vision/twin/membrane.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace beatsim::vision {
namespace {

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument("twin membrane: " + field + ": " + problem);
}

bool albedo_ok(float a) { return std::isfinite(a) && a >= 0 && a <= 1; }

}  // namespace

MembraneSurface::MembraneSurface(TwinMembrane membrane) : m_(std::move(membrane)) {
  const double a = m_.radius, r = m_.dot_diameter / 2;
  require(std::isfinite(a) && a > 0, "radius", "must be positive (mm)");
  require(std::isfinite(m_.dot_diameter) && m_.dot_diameter > 0 && m_.dot_diameter < a, "dot_diameter",
          "must be positive and smaller than the radius (mm)");
  require(std::isfinite(m_.ring_width) && m_.ring_width >= 0, "ring_width", "must be non-negative (mm)");
  require(albedo_ok(m_.rubber_albedo) && albedo_ok(m_.dot_albedo) && albedo_ok(m_.ring_albedo) &&
              albedo_ok(m_.background_albedo),
          "albedo", "must lie in [0, 1]");
  for (std::size_t i = 0; i < m_.dots.size(); ++i) {
    const Eigen::Vector2d& c = m_.dots[i];
    require(c.allFinite() && c.norm() + r < a, "dot " + std::to_string(i),
            "must lie entirely inside the disc (centre radius + dot radius < a)");
    for (std::size_t k = 0; k < i; ++k)
      require((c - m_.dots[k]).norm() > m_.dot_diameter, "dot " + std::to_string(i),
              "overlaps dot " + std::to_string(k));
  }
  if (m_.displacement) {
    const auto check = [&](double x, double y) {
      require(m_.displacement(x, y).allFinite(), "displacement",
              "is not finite at (" + std::to_string(x) + ", " + std::to_string(y) + ") mm");
    };
    for (int j = 0; j <= 20; ++j)
      for (int i = 0; i <= 20; ++i) {
        const double x = a * (i / 10.0 - 1), y = a * (j / 10.0 - 1);
        if (x * x + y * y < a * a) check(x, y);
      }
    for (const auto& c : m_.dots) check(c.x(), c.y());
  }
  // Bucket grid over [-a, a]^2 so albedo() looks at one cell's few dots, not all of them.
  cell_ = std::max(m_.dot_diameter, 2.0);
  cells_ = static_cast<int>(std::ceil(2 * a / cell_));
  grid_.assign(static_cast<std::size_t>(cells_ * cells_), {});
  for (std::size_t k = 0; k < m_.dots.size(); ++k) {
    const Eigen::Vector2d& c = m_.dots[k];
    const int i0 = static_cast<int>(std::floor((c.x() - r + a) / cell_));
    const int i1 = static_cast<int>(std::floor((c.x() + r + a) / cell_));
    const int j0 = static_cast<int>(std::floor((c.y() - r + a) / cell_));
    const int j1 = static_cast<int>(std::floor((c.y() + r + a) / cell_));
    for (int j = std::max(j0, 0); j <= std::min(j1, cells_ - 1); ++j)
      for (int i = std::max(i0, 0); i <= std::min(i1, cells_ - 1); ++i)
        grid_[static_cast<std::size_t>(j * cells_ + i)].push_back(static_cast<int>(k));
  }
}

Eigen::Vector3d MembraneSurface::position(const Eigen::Vector2d& uv) const {
  Eigen::Vector3d p(uv.x(), uv.y(), 0);
  if (m_.displacement && uv.squaredNorm() < m_.radius * m_.radius) p += m_.displacement(uv.x(), uv.y());
  return p;
}

bool MembraneSurface::initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                                    double& s) const {
  if (!(std::abs(d.z()) > 1e-9)) return false;
  s = -o.z() / d.z();  // the rest plane z = 0
  if (!(s > 0)) return false;
  uv = (o + s * d).head<2>();
  return true;
}

float MembraneSurface::albedo(const Eigen::Vector2d& uv) const {
  const double a = m_.radius, rho2 = uv.squaredNorm();
  if (rho2 >= a * a) {
    const double ring = a + m_.ring_width;
    return rho2 < ring * ring ? m_.ring_albedo : m_.background_albedo;
  }
  const int i = static_cast<int>((uv.x() + a) / cell_), j = static_cast<int>((uv.y() + a) / cell_);
  if (i >= 0 && j >= 0 && i < cells_ && j < cells_) {
    const double r2 = m_.dot_diameter * m_.dot_diameter / 4;
    for (int k : grid_[static_cast<std::size_t>(j * cells_ + i)])
      if ((uv - m_.dots[static_cast<std::size_t>(k)]).squaredNorm() < r2) return m_.dot_albedo;
  }
  return m_.rubber_albedo;
}

std::vector<Eigen::Vector3d> MembraneSurface::dot_positions() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(m_.dots.size());
  for (const auto& c : m_.dots) out.push_back(position(c));
  return out;
}

}  // namespace beatsim::vision
