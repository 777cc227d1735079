// apps/session/vision_stage.hpp
// The vision stage of a session, wired here because haptic knows no vision: stereo frames (a loop
// pre-rendered once by the digital twin, or recorded frames as `beatsim track` reads them) played
// at the camera rate, each tracked by the real dot tracker (vision/dot_tracker.hpp: rectification,
// blobs, scanline matching, triangulation) into a TrackedFrame. A frame with a lost dot
// is still delivered with that dot invalid (the FEM holds it); a frame where the tracker sees too
// few dots is flagged invalid (the last good model stays in force).
#pragma once

#include <cmath>
#include <memory>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/session/frame_source.hpp"
#include "mesh/scene.hpp"
#include "vision/camera.hpp"
#include "vision/dot_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"
#include "vision/sequence.hpp"
#include "vision/ssd_tracker.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"

namespace beatsim::session {

struct StereoLoop {
  std::vector<vision::StereoImages> frames;
  std::string what;  // for the summary
};

// The beating membrane of the twin: the clamped disc bulges by the deflection shape of a clamped
// circular plate under uniform pressure, w = A(t) (1 - r^2/a^2)^2 (Roark, table 11.2 case 10b),
// with A(t) = amplitude (1 - cos(2 pi f t)) / 2 + harmonic; independent of the FEM that estimates
// it. One beat is `frames` frames at the camera rate (f = rate / frames), so the loop is seamless.
vision::DisplacementField beating_bulge(double radius, double amplitude, double t, double beat_hz);

StereoLoop render_beating_membrane(const mesh::Scene& scene, const vision::StereoRig& rig, int frames,
                                   double camera_rate, double amplitude, int supersample,
                                   std::ostream* progress);

// Recorded frames (--left/--right patterns or videos, or one side-by-side video), read once.
StereoLoop read_recorded_frames(const std::string& left, const std::string& right,
                                const std::string& stereo_video, const vision::StereoRig& rig,
                                std::ostream* progress);

// The twin's beating heart patch (vision::BeatingMotion: the cardiac waveform with its rise and
// bulge; respiration off so one beat of `frames` frames loops seamlessly), pre-rendered once.
// Also returns, through seeds, where the material points uv project in the first left image.
StereoLoop render_beating_heart(const mesh::Scene& scene, const vision::StereoRig& rig, int frames,
                                double camera_rate, int supersample, const std::vector<Eigen::Vector2d>& uv,
                                std::vector<Eigen::Vector2d>& seeds, std::ostream* progress);

// The SSD correlation tracker (paper 3.4), one per tracked point, seeded at the given pixels of the
// first left image, on the frames of a loop.
class SsdTrackedFrames final : public FrameSource {
 public:
  SsdTrackedFrames(const vision::StereoRig& rig, std::vector<Eigen::Vector2d> seeds, StereoLoop loop,
                   double min_valid_fraction = 0.5);
  void track(std::uint64_t k, double t, TrackedFrame& frame) override;
  std::string name() const override;

 private:
  vision::StereoRig rig_;
  std::unique_ptr<vision::Rectifier> rect_;
  std::vector<Eigen::Vector2d> seeds_;
  StereoLoop loop_;
  double min_valid_fraction_;
  std::vector<std::unique_ptr<vision::SsdTracker>> trackers_;
  bool started_ = false;
};

// The real dot tracker on the frames of a loop, frame k of the session = loop frame k mod N.
class DotTrackedFrames final : public FrameSource {
 public:
  // min_valid: a frame with fewer valid dots is flagged invalid.
  DotTrackedFrames(const vision::StereoRig& rig, std::vector<Eigen::Vector2d> layout, StereoLoop loop,
                   bool dark_dots = true, int min_valid = 6);

  void track(std::uint64_t k, double t, TrackedFrame& frame) override;
  std::string name() const override;
  std::size_t loop_length() const { return loop_.frames.size(); }

 private:
  vision::StereoRig rig_;
  std::unique_ptr<vision::Rectifier> rect_;
  StereoLoop loop_;
  int min_valid_;
  std::unique_ptr<vision::DotTracker> tracker_;
};

}  // namespace beatsim::session
