// apps/session/frame_source.hpp
// What the vision thread of a session hands the model thread, once per camera frame: the tracked
// points (world, mm) with their validity, stamped with the session time of the frame. A real
// tracker (dot tracker + triangulation, SSD tracker, recorded frames: apps/session/vision_stage.hpp)
// sits behind FrameSource; StampedFrames is the stand-in used with scripted motion.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace beatsim::session {

// The vision-to-FEM hand-off.
struct TrackedFrame {
  double time = 0;             // s, session clock of the frame
  std::uint64_t sequence = 0;  // camera frame counter, from 1
  bool valid = false;          // false: the tracker flagged the frame (occlusion, lost dots, drop-out)
  std::vector<Eigen::Vector3d> points;    // tracked positions, world, mm (empty: scripted motion)
  std::vector<std::uint8_t> point_valid;  // per point
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Fills `frame` for camera frame k (from 1) at session time t (s). Runs in the vision thread at
  // the camera rate; may allocate; throws std::runtime_error when the source fails.
  virtual void track(std::uint64_t k, double t, TrackedFrame& frame) = 0;
  virtual std::string name() const = 0;
};

// The stand-in for scripted motion: every frame valid, no points (the model stage moves its
// boundary by a function of the frame's time stamp).
class StampedFrames final : public FrameSource {
 public:
  void track(std::uint64_t k, double t, TrackedFrame& frame) override;
  std::string name() const override;
};

}  // namespace beatsim::session
