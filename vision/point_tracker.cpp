// vision/point_tracker.cpp
#include "vision/point_tracker.hpp"

#include <cmath>

#include "vision/detail/match.hpp"

namespace beatsim::vision {

cv::Rect search_window(const Eigen::Vector2d& c, double area, double gate, double margin) {
  const double radius = std::sqrt(std::max(area, 4.0) / M_PI);
  const int half = static_cast<int>(std::ceil(gate + 1.5 * radius + margin));
  return {static_cast<int>(std::lround(c.x())) - half, static_cast<int>(std::lround(c.y())) - half,
          2 * half + 1, 2 * half + 1};
}

void PointTracker::init(const cv::Mat& gray, const std::vector<Eigen::Vector2d>& seeds) {
  tracks_.assign(seeds.size(), TrackedBlob{});
  for (size_t i = 0; i < seeds.size(); ++i) tracks_[i].position = seeds[i];
  step(gray, true);
}

void PointTracker::track(const cv::Mat& gray) { step(gray, false); }

void PointTracker::step(const cv::Mat& gray, bool first) {
  const size_t n = tracks_.size();
  predicted_.resize(n);
  claim_.assign(n, -1);
  found_.clear();
  for (size_t i = 0; i < n; ++i) {
    const TrackedBlob& t = tracks_[i];
    // Velocity is only trusted while the track is continuous.
    predicted_[i] = t.position + (t.frames_lost == 0 ? t.velocity : Eigen::Vector2d::Zero());
  }
  const double gate_base = first ? params_.init_gate : params_.gate;
  for (size_t i = 0; i < n; ++i) {
    const TrackedBlob& t = tracks_[i];
    // A lost track widens its gate a little per lost frame (the dot kept moving), up to init_gate.
    const double gate = std::min(params_.init_gate, gate_base * (1 + 0.5 * t.frames_lost));
    const double area = (first || t.area <= 0) ? params_.blob.max_area : t.area;
    cv::Rect win =
        search_window(predicted_[i], std::min(area, params_.blob.max_area), gate, params_.window_margin);
    detect_blobs(gray, win, params_.blob, ws_, candidates_);
    const detail::Match m = detail::nearest_in_gate(candidates_, gate, [&](const Blob& b) {
      if (!first && t.area > 0 && !detail::similar_area(b.area, t.area, params_.max_area_ratio)) return -1.0;
      return (b.centre - predicted_[i]).norm();
    });
    if (!m.unambiguous(params_.ambiguity)) continue;  // no dot, or two dots in the gate
    const Blob& b = candidates_[static_cast<size_t>(m.best)];
    // The blob must be nearer this track's prediction than any other track's.
    bool nearest = true;
    for (size_t j = 0; j < n && nearest; ++j)
      if (j != i && (b.centre - predicted_[j]).norm() < m.d_best) nearest = false;
    if (!nearest) continue;
    claim_[i] = static_cast<int>(found_.size());
    found_.push_back(b);
  }
  // Two tracks on one blob: neither is trusted.
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (claim_[i] >= 0 && claim_[j] >= 0 &&
          (found_[static_cast<size_t>(claim_[i])].centre - found_[static_cast<size_t>(claim_[j])].centre)
                  .norm() < 1.0)
        claim_[i] = claim_[j] = -2;
  for (size_t i = 0; i < n; ++i) {
    TrackedBlob& t = tracks_[i];
    if (claim_[i] < 0) {
      t.valid = false;
      ++t.frames_lost;
      if (first) t.frames_lost = 1;
      continue;
    }
    const Blob& b = found_[static_cast<size_t>(claim_[i])];
    t.velocity =
        (!first && t.frames_lost == 0) ? Eigen::Vector2d(b.centre - t.position) : Eigen::Vector2d::Zero();
    t.position = b.centre;
    t.area = b.area;
    t.valid = true;
    t.frames_lost = 0;
  }
}

}  // namespace beatsim::vision
