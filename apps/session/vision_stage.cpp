#include "apps/session/vision_stage.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "vision/camera.hpp"
#include "vision/sequence.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"

namespace beatsim::session {

vision::DisplacementField beating_bulge(double radius, double amplitude, double t, double beat_hz) {
  const double w = 2 * std::numbers::pi * beat_hz * t;
  const double A = amplitude * (0.5 - 0.5 * std::cos(w) + 0.1 * std::sin(2 * w));
  return [radius, A](double x, double y) {
    const double q = 1 - (x * x + y * y) / (radius * radius);
    return Eigen::Vector3d(0, 0, q > 0 ? A * q * q : 0.0);
  };
}

StereoLoop render_beating_membrane(const mesh::Scene& scene, const vision::StereoRig& rig, int frames,
                                   double camera_rate, double amplitude, int supersample,
                                   std::ostream* progress) {
  if (frames < 2 || frames > 2000) throw std::invalid_argument("--twin-frames: must lie in 2..2000");
  if (!(std::isfinite(amplitude) && std::abs(amplitude) <= 10))
    throw std::invalid_argument("--beat-amplitude: must lie in [-10, 10] mm");
  vision::Imaging imaging;
  imaging.supersample = supersample;
  const vision::TwinRenderer renderer(rig, imaging);
  const double beat_hz = camera_rate / frames;
  StereoLoop loop;
  loop.frames.reserve(static_cast<std::size_t>(frames));
  for (int k = 0; k < frames; ++k) {
    vision::TwinMembrane m;
    m.radius = scene.membrane.radius;
    m.dots = scene.membrane.dots;
    m.displacement = beating_bulge(scene.membrane.radius, amplitude, k / camera_rate, beat_hz);
    const auto seed = static_cast<std::uint64_t>(1000 + k);
    loop.frames.push_back(renderer.render(vision::MembraneSurface(m), seed,
                                          vision::jittered_lighting(0.03, seed),
                                          vision::jittered_lighting(0.03, seed + 500)));
    if (progress)
      *progress << "\rsession: rendering the twin's beating membrane, frame " << k + 1 << " / " << frames
                << std::flush;
  }
  if (progress) *progress << "\n";
  char what[200];
  std::snprintf(
      what, sizeof what,
      "twin: membrane bulging (1 - r^2/a^2)^2 by up to %.2f mm at %.2f Hz, a loop of %d pre-rendered "
      "frames",
      amplitude, beat_hz, frames);
  loop.what = what;
  return loop;
}

StereoLoop read_recorded_frames(const std::string& left, const std::string& right,
                                const std::string& stereo_video, const vision::StereoRig& rig,
                                std::ostream* progress) {
  if (!stereo_video.empty() && (!left.empty() || !right.empty()))
    throw std::invalid_argument("--stereo-video excludes --left/--right");
  if (stereo_video.empty() && (left.empty() || right.empty()))
    throw std::invalid_argument(
        "--left and --right: give both image sequences (or videos), or --stereo-video");
  vision::StereoSequence seq = stereo_video.empty() ? vision::StereoSequence::pair(left, right)
                                                    : vision::StereoSequence::side_by_side(stereo_video);
  StereoLoop loop;
  cv::Mat l, r;
  while (seq.next(l, r)) {
    if (l.cols != rig.image_width || l.rows != rig.image_height)
      throw vision::ImageError(seq.describe() + ": frame " + std::to_string(seq.frame()) + " is " +
                               std::to_string(l.cols) + "x" + std::to_string(l.rows) + " px but the rig is " +
                               std::to_string(rig.image_width) + "x" + std::to_string(rig.image_height));
    loop.frames.push_back({l.clone(), r.clone()});
    if (progress) *progress << "\rsession: reading recorded frames, " << loop.frames.size() << std::flush;
  }
  if (progress) *progress << "\n";
  if (loop.frames.empty()) throw vision::ImageError(seq.describe() + ": no frames");
  loop.what =
      "recorded frames: " + seq.describe() + ", " + std::to_string(loop.frames.size()) + " frames looped";
  return loop;
}

StereoLoop render_beating_heart(const mesh::Scene& scene, const vision::StereoRig& rig, int frames,
                                double camera_rate, int supersample, const std::vector<Eigen::Vector2d>& uv,
                                std::vector<Eigen::Vector2d>& seeds, std::ostream* progress) {
  if (frames < 2 || frames > 2000) throw std::invalid_argument("--twin-frames: must lie in 2..2000");
  const vision::HeartPatchShape shape{scene.heart.length, scene.heart.width, scene.heart.dome_height};
  const auto texture = std::make_shared<const vision::HeartTexture>(shape, 7);
  vision::BeatingMotion beat;
  beat.heart_rate = camera_rate / frames;
  beat.respiration_amplitude = 0;
  vision::Imaging imaging;
  imaging.supersample = supersample;
  const vision::TwinRenderer renderer(rig, imaging);
  StereoLoop loop;
  for (int k = 0; k < frames; ++k) {
    const vision::HeartSurface surface(texture, beat.state(shape, k / camera_rate));
    if (k == 0) {
      seeds.clear();
      for (const Eigen::Vector2d& p : uv)
        seeds.push_back(vision::project(rig.left, vision::world_to_left(rig, surface.position(p))));
    }
    const auto seed = static_cast<std::uint64_t>(5000 + k);
    loop.frames.push_back(renderer.render(surface, seed));
    if (progress)
      *progress << "\rsession: rendering the twin's beating heart, frame " << k + 1 << " / " << frames
                << std::flush;
  }
  if (progress) *progress << "\n";
  char what[200];
  std::snprintf(
      what, sizeof what,
      "twin: heart patch beating at %.2f Hz (bulge %.1f mm, rise %.1f mm, no respiration), a loop of %d "
      "pre-rendered frames",
      beat.heart_rate, beat.beat_amplitude, beat.beat_lift, frames);
  loop.what = what;
  return loop;
}

SsdTrackedFrames::SsdTrackedFrames(const vision::StereoRig& rig, std::vector<Eigen::Vector2d> seeds,
                                   StereoLoop loop, double min_valid_fraction)
    : rig_(rig),
      rect_(std::make_unique<vision::Rectifier>(rig_)),
      seeds_(std::move(seeds)),
      loop_(std::move(loop)),
      min_valid_fraction_(min_valid_fraction) {
  if (loop_.frames.empty()) throw std::invalid_argument("session: no stereo frames to track");
  for (std::size_t i = 0; i < seeds_.size(); ++i)
    trackers_.push_back(std::make_unique<vision::SsdTracker>(*rect_));
}

void SsdTrackedFrames::track(std::uint64_t k, double t, TrackedFrame& frame) {
  const vision::StereoImages& img = loop_.frames[static_cast<std::size_t>(k % loop_.frames.size())];
  frame.time = t;
  frame.sequence = k;
  frame.points.resize(seeds_.size());
  frame.point_valid.resize(seeds_.size());
  std::size_t valid = 0;
  for (std::size_t i = 0; i < seeds_.size(); ++i) {
    const vision::TrackedPoint& p = started_ ? trackers_[i]->track(img.left, img.right)
                                             : trackers_[i]->init(img.left, img.right, seeds_[i]);
    const bool ok = p.valid && p.world.allFinite();
    frame.points[i] = ok ? p.world : Eigen::Vector3d::Zero();
    frame.point_valid[i] = ok ? 1 : 0;
    valid += ok;
  }
  started_ = true;
  frame.valid = static_cast<double>(valid) >= min_valid_fraction_ * static_cast<double>(seeds_.size());
}

std::string SsdTrackedFrames::name() const {
  return "SSD tracker (" + std::to_string(seeds_.size()) + " points) + triangulation on " + loop_.what +
         ", at the camera rate";
}

DotTrackedFrames::DotTrackedFrames(const vision::StereoRig& rig, std::vector<Eigen::Vector2d> layout,
                                   StereoLoop loop, bool dark_dots, int min_valid)
    : rig_(rig),
      rect_(std::make_unique<vision::Rectifier>(rig_)),
      loop_(std::move(loop)),
      min_valid_(min_valid) {
  if (loop_.frames.empty()) throw std::invalid_argument("session: no stereo frames to track");
  vision::DotTrackerParams params;
  if (dark_dots) params.track.blob.polarity = vision::Polarity::dark;
  params.track.blob.max_area = 400;
  tracker_ = std::make_unique<vision::DotTracker>(*rect_, std::move(layout), params);
}

void DotTrackedFrames::track(std::uint64_t k, double t, TrackedFrame& frame) {
  const vision::StereoImages& img = loop_.frames[static_cast<std::size_t>(k % loop_.frames.size())];
  const vision::TrackedNodes& nodes = tracker_->track(img.left, img.right);
  frame.time = t;
  frame.sequence = k;
  frame.points.resize(nodes.points.size());
  frame.point_valid.resize(nodes.points.size());
  int valid = 0;
  for (std::size_t i = 0; i < nodes.points.size(); ++i) {
    const vision::TrackedPoint& p = nodes.points[i];
    const bool ok = p.valid && p.world.allFinite();
    frame.points[i] = ok ? p.world : Eigen::Vector3d::Zero();
    frame.point_valid[i] = ok ? 1 : 0;
    valid += ok;
  }
  frame.valid = valid >= min_valid_;
}

std::string DotTrackedFrames::name() const {
  return "dot tracker + triangulation on " + loop_.what + ", at the camera rate";
}

}  // namespace beatsim::session
