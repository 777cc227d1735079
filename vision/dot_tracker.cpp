// vision/dot_tracker.cpp
#include "vision/dot_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vision/camera.hpp"
#include "vision/detail/match.hpp"
#include "vision/triangulate.hpp"

namespace beatsim::vision {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Reference areas follow a slowly deforming dot, not a sudden change.
double blend(double reference, double area) { return reference > 0 ? 0.7 * reference + 0.3 * area : area; }

}  // namespace

DotTracker::DotTracker(const Rectifier& rectifier, std::vector<Eigen::Vector2d> layout,
                       DotTrackerParams params)
    : rect_(rectifier), layout_(std::move(layout)), params_(params), blob_(params.track.blob) {
  if (layout_.empty()) throw std::invalid_argument("DotTracker: the dot layout is empty");
  const StereoRig& rig = rect_.rig();
  const std::size_t n = layout_.size();
  seeds_l_.resize(n);
  seeds_r_.resize(n);
  dots_.assign(n, Dot{});
  status_.assign(n, DotStatus::lost);
  for (std::size_t i = 0; i < n; ++i) {
    if (!layout_[i].allFinite())
      throw std::invalid_argument("DotTracker: dot " + std::to_string(i) + " is not finite");
    const Eigen::Vector3d X(layout_[i].x(), layout_[i].y(), 0);
    const Eigen::Vector3d xl = world_to_left(rig, X), xr = world_to_right(rig, X);
    if (!(xl.z() > 0) || !(xr.z() > 0))
      throw std::invalid_argument("DotTracker: dot " + std::to_string(i) +
                                  " lies behind a camera of the rig");
    seeds_l_[i] = project(rig.left, xl);
    seeds_r_[i] = project(rig.right, xr);
    dots_[i].position = seeds_l_[i];
    dots_[i].disparity =
        rect_.to_rectified(Side::left, seeds_l_[i]).x() - rect_.to_rectified(Side::right, seeds_r_[i]).x();
  }
  // The first-frame windows: big enough for max_area, but no dot is wider than about half the
  // distance to its nearest neighbour, so a huge max_area does not pull in the rim and clutter.
  double spacing = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) spacing = std::min(spacing, (seeds_l_[i] - seeds_l_[j]).norm());
  first_radius_ = std::sqrt(std::max(blob_.max_area, 4.0) / M_PI);
  if (std::isfinite(spacing)) first_radius_ = std::min(first_radius_, 0.45 * spacing);
  result_.points.resize(n);
}

void DotTracker::start(const cv::Mat& left, const cv::Mat& right) {
  if (blob_.polarity != Polarity::automatic) return;
  const PointTrackParams& tp = params_.track;
  const int half = static_cast<int>(std::ceil(tp.init_gate + 1.5 * first_radius_ + tp.window_margin));
  const PolarityChoice l = choose_polarity(left, seeds_l_, half, tp.init_gate, blob_, ws_);
  const PolarityChoice r = choose_polarity(right, seeds_r_, half, tp.init_gate, blob_, ws_);
  choice_.bright = l.bright + r.bright;
  choice_.dark = l.dark + r.dark;
  if (choice_.bright != choice_.dark)
    choice_.polarity = choice_.bright > choice_.dark ? Polarity::bright : Polarity::dark;
  else
    choice_.polarity = l.polarity != Polarity::automatic ? l.polarity : r.polarity;
  // Neither polarity finds a dot: track as dark (every dot will be lost, and the caller says so).
  blob_.polarity = choice_.polarity == Polarity::automatic ? Polarity::dark : choice_.polarity;
}

bool DotTracker::whole(const Blob& b, double reference) const {
  // Digitising a small disc alone costs it some symmetry (its boundary pixels, ~ 1 / radius).
  if (b.cut || b.symmetry < params_.min_symmetry - 0.5 / std::sqrt(b.area) || b.clutter > params_.max_clutter)
    return false;
  const double k = params_.partial_area_ratio;
  return !(reference > 0) || (b.area >= k * reference && b.area * k <= reference);
}

const TrackedNodes& DotTracker::track(const cv::Mat& left, const cv::Mat& right) {
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    throw std::invalid_argument("DotTracker: images must be 8-bit grey");
  if (left.size() != rect_.size() || right.size() != rect_.size())
    throw std::invalid_argument("DotTracker: image size disagrees with the rig");
  const bool first = !started_;
  if (first) {
    start(left, right);
    blob_.keep_cut = true;
    started_ = true;
  } else {
    ++result_.frame;
  }
  const PointTrackParams& tp = params_.track;
  const std::size_t n = dots_.size();
  predicted_.resize(n);
  found_.resize(n);
  claim_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Dot& d = dots_[i];
    predicted_[i] = d.position + (d.frames_lost == 0 ? d.velocity : Eigen::Vector2d::Zero());
  }
  // Left image: the blob nearest each prediction, unambiguous and nearer it than any other's.
  for (std::size_t i = 0; i < n; ++i) {
    const Dot& d = dots_[i];
    // A lost dot widens its gate a little per lost frame (it kept moving), up to init_gate.
    const double gate = first ? tp.init_gate : std::min(tp.init_gate, tp.gate * (1 + 0.5 * d.frames_lost));
    const double area = d.area > 0 ? std::min(d.area, blob_.max_area) : M_PI * first_radius_ * first_radius_;
    detect_blobs(left, search_window(predicted_[i], area, gate, tp.window_margin), blob_, ws_, candidates_);
    const detail::Match m = detail::nearest_in_gate(
        candidates_, gate, [&](const Blob& b) { return (b.centre - predicted_[i]).norm(); });
    if (!m.unambiguous(tp.ambiguity)) continue;
    const Blob& b = candidates_[static_cast<std::size_t>(m.best)];
    bool nearest = true;
    for (std::size_t j = 0; j < n && nearest; ++j)
      if (j != i && (b.centre - predicted_[j]).norm() < m.d_best) nearest = false;
    if (!nearest) continue;
    found_[i] = b;
    claim_[i] = 1;
  }
  // Two dots on one blob: neither is trusted.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (claim_[i] != 0 && claim_[j] != 0 && (found_[i].centre - found_[j].centre).norm() < 1.0)
        claim_[i] = claim_[j] = -1;
  // On the first frame the dot's reference is the median whole-looking dot.
  double first_area = 0;
  if (first) {
    std::vector<double> areas;
    for (std::size_t i = 0; i < n; ++i)
      if (claim_[i] > 0 && whole(found_[i], 0)) areas.push_back(found_[i].area);
    first_area = median(areas);
  }
  for (std::size_t i = 0; i < n; ++i) {
    Dot& d = dots_[i];
    result_.points[i] = TrackedPoint{};
    status_[i] = DotStatus::lost;
    if (claim_[i] <= 0) {
      ++d.frames_lost;
      continue;
    }
    const Blob& b = found_[i];
    if (!whole(b, first ? first_area : d.area)) {
      status_[i] = DotStatus::partial;
      ++d.frames_lost;
      continue;
    }
    d.velocity =
        (!first && d.frames_lost == 0) ? Eigen::Vector2d(b.centre - d.position) : Eigen::Vector2d::Zero();
    d.position = b.centre;
    d.area = blend(d.area, b.area);
    d.frames_lost = 0;
    match_right(i, b, right, first);
  }
  return result_;
}

void DotTracker::match_right(std::size_t i, const Blob& lb, const cv::Mat& right, bool first) {
  Dot& d = dots_[i];
  const Eigen::Vector2d l = rect_.to_rectified(Side::left, lb.centre);
  // The scanline band in the rectified right image (the left row +- tolerance, the predicted
  // disparity +- gate), as the bounding box of its corners in the original right image.
  const double tol = params_.row_tolerance, margin = params_.track.window_margin;
  const double gate = (first || d.disparity_age > 0) ? params_.init_disparity_gate : params_.disparity_gate;
  const double xr_pred = l.x() - d.disparity;
  const double radius = std::sqrt(lb.area / M_PI);
  const double half_h = 1.5 * radius + tol + margin, half_w = gate + 1.5 * radius + margin;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector2d o = rect_.to_original(
        Side::right, {xr_pred + ((c & 1) ? half_w : -half_w), l.y() + ((c & 2) ? half_h : -half_h)});
    x0 = std::min(x0, o.x()), x1 = std::max(x1, o.x()), y0 = std::min(y0, o.y()), y1 = std::max(y1, o.y());
  }
  if (!(x1 - x0 < 4 * rect_.size().width) || !(y1 - y0 < 4 * rect_.size().height)) return;
  const cv::Rect band(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0)),
                      static_cast<int>(std::ceil(x1 - x0)) + 1, static_cast<int>(std::ceil(y1 - y0)) + 1);
  detect_blobs(right, band, blob_, ws_, candidates_);
  candidates_rect_.resize(candidates_.size());
  for (std::size_t c = 0; c < candidates_.size(); ++c)
    candidates_rect_[c] = rect_.to_rectified(Side::right, candidates_[c].centre);
  const detail::Match m = detail::nearest_in_gate(candidates_, gate, [&](const Blob& b) {
    const Eigen::Vector2d& r = candidates_rect_[static_cast<std::size_t>(&b - candidates_.data())];
    if (std::abs(r.y() - l.y()) > tol) return -1.0;
    if (!detail::similar_area(b.area, lb.area, params_.track.max_area_ratio)) return -1.0;
    return std::abs(r.x() - xr_pred);
  });
  if (!m.unambiguous(params_.track.ambiguity)) {
    ++d.disparity_age;
    return;
  }
  const Blob& rb = candidates_[static_cast<std::size_t>(m.best)];
  // The right view's reference: its own history, else the left blob (the views see similar dots).
  if (!whole(rb, d.area_right > 0 ? d.area_right : lb.area)) {
    status_[i] = DotStatus::partial;
    ++d.disparity_age;
    return;
  }
  const Eigen::Vector2d r = candidates_rect_[static_cast<std::size_t>(m.best)];
  const Triangulated tri = triangulate(rect_, l, r);
  if (!tri.valid) return;
  d.disparity = l.x() - r.x();
  d.disparity_age = 0;
  d.area_right = blend(d.area_right, rb.area);
  TrackedPoint& p = result_.points[i];
  p.world = tri.world;
  p.left = l;
  p.right = r;
  p.row_residual = tri.row_residual;
  p.quality = 1.0 / (1.0 + std::abs(tri.row_residual));
  p.valid = true;
  status_[i] = DotStatus::tracked;
}

}  // namespace beatsim::vision
