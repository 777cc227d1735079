#include "vision/twin/rig.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "vision/twin/camera.hpp"

namespace beatsim::vision {
namespace {

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument("twin rig: " + field + ": " + problem);
}

// OpenCV camera axes (x right, y down, z forward) looking from `centre` at `target`, image x
// along world x.
Eigen::Matrix3d look_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;  // columns: camera axes in world
  return R;
}

}  // namespace

StereoRig make_twin_rig(const TwinRigSpec& s) {
  require(s.image_width >= 64 && s.image_height >= 64, "image size", "must be at least 64 x 64");
  require(std::isfinite(s.distance) && s.distance > 0, "distance", "must be positive (mm)");
  require(std::isfinite(s.baseline) && s.baseline > 0 && s.baseline < s.distance, "baseline",
          "must be positive and shorter than the distance");
  require(std::isfinite(s.elevation_deg) && std::abs(s.elevation_deg) < 60, "elevation_deg",
          "must lie in (-60, 60)");
  require(std::isfinite(s.lens_focal_mm) && s.lens_focal_mm > 0, "lens_focal_mm", "must be positive");
  require(std::isfinite(s.pixel_pitch_um) && s.pixel_pitch_um > 0, "pixel_pitch_um", "must be positive");
  require(std::isfinite(s.focal_mismatch) && std::abs(s.focal_mismatch) < 0.1, "focal_mismatch",
          "must be below 10 %");
  require(std::isfinite(s.aspect_mismatch) && std::abs(s.aspect_mismatch) < 0.1, "aspect_mismatch",
          "must be below 10 %");
  require(std::isfinite(s.principal_offset_px) && std::abs(s.principal_offset_px) < 50, "principal_offset_px",
          "must be below 50 px");
  require(std::isfinite(s.k1) && std::isfinite(s.k2) && std::isfinite(s.tangential) && std::abs(s.k1) < 1 &&
              std::abs(s.k2) < 1 && std::abs(s.tangential) < 0.05,
          "distortion", "k1, k2 must lie in (-1, 1) and the tangential term below 0.05");
  require(std::isfinite(s.membrane_radius) && s.membrane_radius > 0, "membrane_radius", "must be positive");
  require(std::isfinite(s.margin_px) && s.margin_px >= 0, "margin_px", "must be non-negative");

  StereoRig rig;
  rig.image_width = s.image_width;
  rig.image_height = s.image_height;
  const double f = s.lens_focal_mm / (s.pixel_pitch_um * 1e-3);
  const double cx = (s.image_width - 1) / 2.0, cy = (s.image_height - 1) / 2.0;
  const double o = s.principal_offset_px;
  // The two cameras differ by lens tolerances; opposite signs keep the pair generic.
  rig.left.K << f, 0, cx + o, 0, f * (1 + s.aspect_mismatch), cy - 0.6 * o, 0, 0, 1;
  const double fr = f * (1 + s.focal_mismatch);
  rig.right.K << fr, 0, cx - 0.7 * o, 0, fr * (1 - s.aspect_mismatch), cy + 0.4 * o, 0, 0, 1;
  rig.left.D << s.k1, s.k2, s.tangential, -0.5 * s.tangential, 0;
  rig.right.D << 0.9 * s.k1, 1.1 * s.k2, -0.6 * s.tangential, s.tangential, 0;

  // Camera centres: the midpoint at `distance` from the membrane centre on the elevated axis,
  // the baseline along world x; each camera aims at the centre (verge = 2 atan(b / 2d)).
  const double e = s.elevation_deg * std::numbers::pi / 180;
  const Eigen::Vector3d mid(0, -s.distance * std::sin(e), s.distance * std::cos(e));
  const Eigen::Vector3d cl = mid - Eigen::Vector3d(s.baseline / 2, 0, 0);
  const Eigen::Vector3d cr = mid + Eigen::Vector3d(s.baseline / 2, 0, 0);
  const Eigen::Matrix3d R_wl = look_at(cl, Eigen::Vector3d::Zero());
  const Eigen::Matrix3d R_wr = look_at(cr, Eigen::Vector3d::Zero());
  rig.R_wl = R_wl;
  rig.t_wl = cl;
  rig.R = R_wr.transpose() * R_wl;  // X_r = R_rw (R_wl X_l + c_l - c_r)
  rig.T = R_wr.transpose() * (cl - cr);

  // The disc's rim (and a 3 mm lip of the clamping ring) must be seen by both cameras with margin.
  for (int i = 0; i < 360; ++i) {
    const double phi = i * std::numbers::pi / 180;
    const double r = s.membrane_radius + 3;
    const PointTruth t = observe(rig, Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0));
    for (const Eigen::Vector2d& px : {t.left, t.right}) {
      const bool inside = (t.in_left && t.in_right) && px.x() >= s.margin_px && px.y() >= s.margin_px &&
                          px.x() <= s.image_width - 1 - s.margin_px &&
                          px.y() <= s.image_height - 1 - s.margin_px;
      require(inside, "field of view",
              "the membrane disc (radius " + std::to_string(s.membrane_radius) +
                  " mm) does not fit both images with a " + std::to_string(s.margin_px) +
                  " px margin; lower lens_focal_mm or raise distance");
    }
  }
  return rig;
}

}  // namespace beatsim::vision
