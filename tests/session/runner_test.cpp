// The session runtime's threads (short real-time runs, robust properties only): snapshots while it
// runs, a failing frame source ends it and is reported, one CPU falls back without pinning.
#include <pthread.h>
#include <sched.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "apps/session/runner.hpp"
#include "apps/session/synthetic_stage.hpp"
#include "fem/roark.hpp"
#include "haptic/input_device.hpp"
#include "haptic/servo_loop.hpp"

namespace beatsim::session {
namespace {

using haptic::InputDevice;
using haptic::monotonic_seconds;

double roark_centre_stiffness() {
  const fem::Plate plate{27.2, 0.45, 39.0, 1.6};
  return fem::roark_force_from_deflection(1.0, 0.0, plate);
}

SyntheticStage membrane(haptic::RimMotion rim = [](const Eigen::Vector3d&, double) {
  return Eigen::Vector3d::Zero();
}) {
  return SyntheticStage({.centre_stiffness = roark_centre_stiffness()}, std::move(rim));
}

TEST(SessionRunner, ShortBackgroundSessionServesSnapshotsAndStops) {
  SyntheticStage m = membrane(haptic::beating_rim(39));
  InputDevice dev(1e-3);
  SessionConfig cfg;
  cfg.duration = 0;  // until stop()
  cfg.servo.log_capacity = 1 << 13;
  SessionRunner runner(dev, m, cfg);
  SessionSnapshot snap;
  EXPECT_FALSE(runner.snapshot(snap));
  runner.start();
  EXPECT_TRUE(runner.running());
  bool contact = false, force_up = false, surface_moved = false;
  std::uint64_t first_seq = 0;
  double last_fps = 0, last_fem = 0, last_haptic = 0;
  const double t0 = monotonic_seconds();
  for (int k = 0; monotonic_seconds() - t0 < 2.0; ++k) {  // the viewer at ~30 Hz
    const double z = k < 20 ? 5 - 0.35 * k : -2;
    dev.set_pose({2, 1, z});
    ASSERT_TRUE(runner.snapshot(snap));
    ASSERT_EQ(snap.surface.size(), m.membrane().rest_surface().positions.size());
    ASSERT_EQ(snap.triangles.size(), m.membrane().rest_surface().triangles.size());
    if (k == 0) first_seq = snap.model_sequence;
    surface_moved |= snap.model_sequence > first_seq;
    contact |= snap.contact;
    force_up |= snap.contact && snap.force.z() > 0.05 && dev.commanded_force().force.z() > 0.05;
    EXPECT_TRUE(snap.force.allFinite());
    // The best window of each rate: a stall of the loaded machine may spoil any one window.
    last_fps = std::max(last_fps, snap.vision_fps);
    last_fem = std::max(last_fem, snap.fem_hz);
    last_haptic = std::max(last_haptic, snap.haptic_hz);
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
  }
  EXPECT_TRUE(runner.running());
  runner.stop();
  const SessionSummary s = runner.wait();
  EXPECT_FALSE(runner.running());
  std::printf("runner: %llu ticks, vision %.1f fps, FEM %.1f Hz, haptic %.1f Hz, %s, %s\n",
              static_cast<unsigned long long>(s.timing.ticks_total), last_fps, last_fem, last_haptic,
              s.servo_cpu.c_str(), s.missed_reason.c_str());
  EXPECT_TRUE(surface_moved);
  EXPECT_TRUE(contact);
  EXPECT_TRUE(force_up);
  EXPECT_NEAR(snap.stylus.z(), -2, 0.05);  // the pose written by this (viewer) thread
  // Robust rate checks only (a loaded 2-core machine): each stage reached its rate in some window.
  EXPECT_GT(last_haptic, 800);
  EXPECT_LT(last_haptic, 1300);
  EXPECT_GT(last_fps, 20);
  EXPECT_LT(last_fps, 45);
  EXPECT_GT(last_fem, 15);
  EXPECT_GE(s.solves, 20u);
  EXPECT_GT(s.timing.ticks_total, 1000u);
  EXPECT_LT(s.timing.ticks_total, 4000u);  // stop() ended the open-ended session
  EXPECT_GE(s.frames, 40u);
  EXPECT_EQ(s.timing.nonfinite, 0u);
  EXPECT_FALSE(s.missed_reason.empty());
  if (std::thread::hardware_concurrency() >= 2) {  // pinned: the idle spinner ran on the servo CPU
    EXPECT_GE(s.probe_stalls, 0);
    EXPECT_LE(s.late_in_cpu_stall, static_cast<std::int64_t>(s.timing.ticks_late));
    EXPECT_THAT(s.servo_cpu, ::testing::HasSubstr("pinned"));
  }
}

TEST(SessionRunner, AFailingFrameSourceEndsTheSessionAndIsReported) {
  struct Failing final : FrameSource {
    void track(std::uint64_t k, double t, TrackedFrame& f) override {
      if (k >= 5) throw std::runtime_error("camera unplugged");
      f.time = t;
      f.valid = true;
    }
    std::string name() const override { return "failing"; }
  } source;
  SyntheticStage m = membrane();
  InputDevice dev(1e-3);
  SessionConfig cfg;
  cfg.duration = 5;
  SessionRunner runner(dev, m, cfg, &source);
  runner.start();
  const double t0 = monotonic_seconds();
  EXPECT_THROW(
      {
        try {
          runner.wait();
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "camera unplugged");
          throw;
        }
      },
      std::runtime_error);
  EXPECT_LT(monotonic_seconds() - t0, 2.0);  // stopped at the failure, not after 5 s
}

TEST(SessionRunner, FallsBackGracefullyOnOneCpu) {
  SessionSummary s;
  std::thread one_cpu([&] {  // the runner sees the CPUs of the thread that starts it
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(0, &set);
    ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof set, &set), 0);
    SyntheticStage m = membrane();
    InputDevice dev(1e-3);
    SessionConfig cfg;
    cfg.duration = 0.6;
    SessionRunner runner(dev, m, cfg);
    runner.start();
    s = runner.wait();
  });
  one_cpu.join();
  EXPECT_THAT(s.servo_cpu, ::testing::HasSubstr("not pinned (1 CPU"));
  EXPECT_EQ(s.probe_stalls, -1);  // no spinner beside the servo thread on a shared CPU
  EXPECT_GT(s.timing.ticks_total, 300u);
  EXPECT_GT(s.solves, 5u);
}

}  // namespace
}  // namespace beatsim::session
