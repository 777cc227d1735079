// vision/dot_tracker.cpp
#include "vision/dot_tracker.hpp"

#include <cmath>
#include <stdexcept>

#include "vision/camera.hpp"
#include "vision/detail/match.hpp"
#include "vision/triangulate.hpp"

namespace beatsim::vision {

DotTracker::DotTracker(const Rectifier& rectifier, std::vector<Eigen::Vector2d> layout,
                       DotTrackerParams params)
    : rect_(rectifier), layout_(std::move(layout)), params_(params), left_(params.track) {
  if (layout_.empty()) throw std::invalid_argument("DotTracker: the dot layout is empty");
  const StereoRig& rig = rect_.rig();
  seeds_.resize(layout_.size());
  disparity_.resize(layout_.size());
  disparity_age_.assign(layout_.size(), 0);
  for (size_t i = 0; i < layout_.size(); ++i) {
    if (!layout_[i].allFinite())
      throw std::invalid_argument("DotTracker: dot " + std::to_string(i) + " is not finite");
    const Eigen::Vector3d X(layout_[i].x(), layout_[i].y(), 0);
    const Eigen::Vector3d xl = world_to_left(rig, X), xr = world_to_right(rig, X);
    if (!(xl.z() > 0) || !(xr.z() > 0))
      throw std::invalid_argument("DotTracker: dot " + std::to_string(i) +
                                  " lies behind a camera of the rig");
    seeds_[i] = rect_.to_rectified(Side::left, project(rig.left, xl));
    disparity_[i] = seeds_[i].x() - rect_.to_rectified(Side::right, project(rig.right, xr)).x();
  }
  result_.points.resize(layout_.size());
}

const TrackedNodes& DotTracker::track(const cv::Mat& left, const cv::Mat& right) {
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    throw std::invalid_argument("DotTracker: images must be 8-bit grey");
  rect_.rectify(Side::left, left, rect_l_);
  rect_.rectify(Side::right, right, rect_r_);
  return track_rectified(rect_l_, rect_r_);
}

const TrackedNodes& DotTracker::track_rectified(const cv::Mat& left_rect, const cv::Mat& right_rect) {
  if (left_rect.size() != rect_.size() || right_rect.size() != rect_.size())
    throw std::invalid_argument("DotTracker: image size disagrees with the rig");
  const bool first = !started_;
  if (first) {
    left_.init(left_rect, seeds_);
    started_ = true;
  } else {
    left_.track(left_rect);
    ++result_.frame;
  }
  const auto& tracks = left_.tracks();
  const double tol = params_.row_tolerance;
  for (size_t i = 0; i < tracks.size(); ++i) {
    TrackedPoint& p = result_.points[i];
    p = TrackedPoint{};
    const TrackedBlob& t = tracks[i];
    if (!t.valid) continue;
    // The scanline band in the right image: the left row +- tolerance, the predicted disparity +- gate.
    const bool fresh = first || disparity_age_[i] > 0;
    const double gate = fresh ? params_.init_disparity_gate : params_.disparity_gate;
    const double xr_pred = t.position.x() - disparity_[i];
    const double radius = std::sqrt(t.area / M_PI);
    const int half_h = static_cast<int>(std::ceil(1.5 * radius + tol + params_.track.window_margin));
    const int half_w = static_cast<int>(std::ceil(gate + 1.5 * radius + params_.track.window_margin));
    const cv::Rect band(static_cast<int>(std::lround(xr_pred)) - half_w,
                        static_cast<int>(std::lround(t.position.y())) - half_h, 2 * half_w + 1,
                        2 * half_h + 1);
    detect_blobs(right_rect, band, params_.track.blob, ws_, candidates_);
    const detail::Match m = detail::nearest_in_gate(candidates_, gate, [&](const Blob& b) {
      if (std::abs(b.centre.y() - t.position.y()) > tol) return -1.0;
      if (!detail::similar_area(b.area, t.area, params_.track.max_area_ratio)) return -1.0;
      return std::abs(b.centre.x() - xr_pred);
    });
    if (!m.unambiguous(params_.track.ambiguity)) {
      ++disparity_age_[i];
      continue;
    }
    const Eigen::Vector2d r = candidates_[static_cast<size_t>(m.best)].centre;
    const Triangulated tri = triangulate(rect_, t.position, r);
    if (!tri.valid) continue;
    disparity_[i] = t.position.x() - r.x();
    disparity_age_[i] = 0;
    p.world = tri.world;
    p.left = t.position;
    p.right = r;
    p.row_residual = tri.row_residual;
    p.quality = 1.0 / (1.0 + std::abs(tri.row_residual));
    p.valid = true;
  }
  return result_;
}

}  // namespace beatsim::vision
