// Session recording round trip and metrics against closed-form values of synthetic sessions.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/preview_mesh.hpp"
#include "render/session.hpp"
#include "render/vtk_io.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;

// 2 s at 1 kHz: stylus on a circle of radius 10 mm, one turn per second (path 2 * 2 pi 10 mm);
// force magnitude ramps 0 -> 2 N linearly (above 1.5 N for the last 0.5 s); contact while t >= 0.5.
SessionLog synthetic(double rate = 1000) {
  SessionLog log;
  const int n = static_cast<int>(2 * rate);
  for (int i = 0; i <= n; ++i) {
    const double t = i / rate;
    SessionSample s;
    s.t = t;
    s.stylus = {10 * std::cos(2 * M_PI * t), 10 * std::sin(2 * M_PI * t), 1};
    s.proxy = s.stylus;
    s.force = Eigen::Vector3d(0.6, 0, 0.8) * t;  // |F| = t
    s.contact = t >= 0.5;
    log.samples.push_back(s);
  }
  return log;
}

TEST(Session, MetricsMatchClosedForm) {
  const SessionLog log = synthetic();
  const SessionMetrics m = session_metrics(log, 1.5);
  EXPECT_EQ(m.samples, 2001);
  EXPECT_DOUBLE_EQ(m.duration_s, 2.0);
  EXPECT_NEAR(m.peak_force_N, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.peak_time_s, 2.0);
  EXPECT_NEAR(m.time_above_limit_s, 0.5, 1.5e-3);
  EXPECT_EQ(m.limit_crossings, 1);
  EXPECT_NEAR(m.contact_time_s, 1.5, 1.5e-3);
  EXPECT_NEAR(m.mean_contact_force_N, 1.25, 2e-3);  // mean of t over [0.5, 2]
  EXPECT_NEAR(m.path_length_mm, 4 * M_PI * 10, 1e-3);
  EXPECT_THROW(session_metrics(log, 0), std::invalid_argument);
}

TEST(Session, RecorderRoundTrip) {
  const fs::path dir = test::scratch_dir("session_roundtrip");
  const mesh::TetMesh m = preview_mesh(mesh::load_scene("heart_patch"), 4, 3, 1);
  const Surface s = boundary_surface(m);
  const SessionLog truth = synthetic(200);
  {
    SessionRecorder rec(dir, s, {{"scene", "heart_patch"}, {"safe_force_N", "1.5"}});
    for (size_t i = 0; i < truth.samples.size(); ++i) {
      rec.add_sample(truth.samples[i]);
      if (i % 20 == 0) {
        Eigen::MatrixX3d p = s.vertices;
        p.col(2).array() -= truth.samples[i].t;
        rec.add_surface(truth.samples[i].t, p);
      }
    }
    EXPECT_THROW(rec.add_sample(truth.samples.front()), std::invalid_argument);  // time going back
    SessionSample bad = truth.samples.back();
    bad.t += 1;
    bad.force.x() = NAN;
    EXPECT_THROW(rec.add_sample(bad), std::invalid_argument);
  }
  const SessionLog back = read_session_log(dir);
  ASSERT_EQ(back.samples.size(), truth.samples.size());
  for (size_t i = 0; i < truth.samples.size(); ++i) {
    EXPECT_NEAR(back.samples[i].t, truth.samples[i].t, 1e-9);
    EXPECT_TRUE(back.samples[i].stylus.isApprox(truth.samples[i].stylus, 1e-8));
    EXPECT_TRUE(back.samples[i].force.isApprox(truth.samples[i].force, 1e-8) ||
                truth.samples[i].force.norm() < 1e-12);
    EXPECT_EQ(back.samples[i].contact, truth.samples[i].contact);
  }
  EXPECT_EQ(back.meta.at("scene"), "heart_patch");
  EXPECT_EQ(back.meta.at("safe_force_N"), "1.5");
  const auto frames = read_pvd(dir / "surface.pvd");
  ASSERT_EQ(frames.size(), 21u);
  EXPECT_NEAR(frames[5].first, truth.samples[100].t, 1e-12);
  const PolyFrame f = read_vtp(frames[5].second, "displacement");
  EXPECT_NEAR(f.values(0, 2), -truth.samples[100].t, 1e-12);
  std::vector<double> times;
  for (const auto& e : frames) times.push_back(e.first);
  EXPECT_EQ(frame_at(times, -1), 0u);
  EXPECT_EQ(frame_at(times, times[7] + 1e-6), 7u);
  EXPECT_EQ(frame_at(times, 99), times.size() - 1);
}

TEST(Session, BadLogsNameFileAndLine) {
  const fs::path dir = test::scratch_dir("session_bad");
  EXPECT_THROW(read_session_log(dir), std::invalid_argument);  // no session.csv
  auto write = [&](const std::string& body) {
    std::ofstream(dir / "session.csv") << session_csv_header() << "\n" << body;
  };
  write("0,0,0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,x,0,0,0\n");
  try {
    read_session_log(dir);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("session.csv:3"), std::string::npos) << e.what();
  }
  write("0,0,0,0,0,0,0,0,0,0,0,7\n");
  EXPECT_THROW(read_session_log(dir), std::invalid_argument);  // 12 columns
  write("0.2,0,0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0,0,0,0\n");
  EXPECT_THROW(read_session_log(dir), std::invalid_argument);  // time going back
  write("0,0,0,0,0,0,0,0,0,0,2\n");
  EXPECT_THROW(read_session_log(dir), std::invalid_argument);  // contact not 0/1
  std::ofstream(dir / "session.csv") << "t_s,stylus_x_mm\n0,1\n";
  try {
    read_session_log(dir);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stylus_y_mm"), std::string::npos) << e.what();
  }
}

// The haptic session's per-tick log (apps/session/runner.cpp header), given as a file.
TEST(Session, ReadsTheHapticLoopLog) {
  const fs::path dir = test::scratch_dir("session_haptic_log");
  std::ofstream(dir / "tick.csv")
      << "time_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,proxy_x_mm,proxy_y_mm,proxy_z_mm,contact,depth_mm,"
         "force_x_N,force_y_N,force_z_N,requested_x_N,requested_y_N,requested_z_N,model_age_s,"
         "model_sequence,watchdog,lateness_us,compute_us\n"
      << "0.000000,0,0,5,0,0,5,0,0,0,0,0,0,0,0,-1,0,0,1.0,2.0\n"
      << "0.001000,3,4,-1,3,4,0,1,1.0,0.1,0.2,0.9,0.1,0.2,0.9,0.01,3,0,1.5,2.5\n";
  const SessionLog log = read_session_log(dir / "tick.csv");
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(log.samples[1].t, 0.001);
  EXPECT_TRUE(log.samples[1].stylus.isApprox(Eigen::Vector3d(3, 4, -1)));
  EXPECT_TRUE(log.samples[1].force.isApprox(Eigen::Vector3d(0.1, 0.2, 0.9)));
  EXPECT_TRUE(log.samples[1].contact);
  EXPECT_FALSE(log.samples[0].contact);
  EXPECT_NEAR(session_metrics(log, 1).path_length_mm, std::sqrt(9 + 16 + 36), 1e-12);
}

}  // namespace
}  // namespace beatsim::render
