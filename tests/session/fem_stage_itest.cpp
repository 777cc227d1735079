// The session's fem stages (apps/session/fem_stage.hpp) and vision stage (apps/session/vision_stage.hpp): at
// every refresh the local model's force equals a full FEM re-solve with the contact nodes prescribed, to 1e-6
// relative (scripted clamp motion, and tracked dots as Dirichlet conditions); the dot tracker on the twin's
// beating membrane recovers the truth; frames the tracker flags keep the last good model in a real session.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "apps/session/fem_stage.hpp"
#include "apps/session/runner.hpp"
#include "apps/session/vision_stage.hpp"
#include "fem/condensation.hpp"
#include "fem/constraints.hpp"
#include "fem/model.hpp"
#include "haptic/contact_model.hpp"
#include "haptic/input_device.hpp"
#include "mesh/make_mesh.hpp"
#include "vision/rig.hpp"
#include "vision/twin/heart.hpp"

namespace beatsim::session {
namespace {

using namespace beatsim::haptic;  // the servo core's values the stages fill

TEST(FemStage, LocalModelEqualsAFullResolveAtEveryRefresh) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  const RimMotion rim = beating_rim(scene.membrane.radius);
  FemMembraneStage stage(scene, rim, 6);
  const fem::FemModel& model = stage.model();
  const mesh::TetMesh& m = model.mesh();
  ContactFeedback fb;
  fb.stylus = {6, 4, 1};
  ContactModel out;
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0, 0.3);
  double worst = 0;
  for (int k = 0; k < 5; ++k) {
    const double t = 0.1 + k / 30.0;
    stage.refresh(t, fb, k + 1, out);
    ASSERT_TRUE(prepare_contact_model(out)) << "refresh " << k;
    const std::vector<int>& c = stage.contact();
    // Reference: clamp by the beat and c prescribed at perturbed displacements, the same loads
    // elsewhere; the force holding c = reaction + the load applied there.
    fem::Constraints cons;
    for (int node : m.set("clamp")) cons.prescribe(node, rim(m.nodes.row(node).transpose(), t));
    const int n = 3 * out.local.count;
    fem::LocalModel::Vector u = out.local.u0, f;
    for (int i = 0; i < n; ++i) u[i] += N(rng);
    for (int i = 0; i < out.local.count; ++i) cons.prescribe(c[i], u.segment<3>(3 * i));
    fem::FemModel full(m, scene.material, cons);
    fem::FemState st = full.make_state();
    Eigen::VectorXd loads = stage.loads();
    for (int node : c) loads.segment<3>(3 * node).setZero();  // prescribed: no load enters the solve there
    full.solve(cons.values(), loads, st);
    // With c prescribed (and no load left on it) the force that holds c there is its reaction.
    Eigen::VectorXd ref(n);
    for (int i = 0; i < out.local.count; ++i) ref.segment<3>(3 * i) = st.reaction.segment<3>(3 * c[i]);
    out.local.force(u, f);
    const double err = (f.head(n) - ref).norm() / ref.norm();
    worst = std::max(worst, err);
    // Next refresh: touching a face near the stylus with a force.
    fb.contact = true;
    fb.triangle = closest_point(out.surface, fb.stylus, 1e9).triangle;
    fb.bary = Eigen::Vector3d(0.3, 0.3, 0.4);
    fb.force_on_tissue = Eigen::Vector3d(0.05, -0.02, -0.4 - 0.2 * k);
  }
  std::printf("fem local model vs full re-solve: worst relative error %.3g (%d nodes)\n", worst,
              m.node_count());
  EXPECT_LT(worst, 1e-6);
}

// What the model stage hands the loop for the run-time switches: the paper's 47 nodes (31 dots,
// 16 rim) where the solve left them, and eq. 4.1's compliance y/W at the contact point (against
// fem::roark_* directly: the load that deflects that point by y, divided by y, is its stiffness).
TEST(FemStage, FillsThePapersNodesAndTheRoarkCompliance) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  FemMembraneStage stage(scene, beating_rim(scene.membrane.radius), 6);
  ContactFeedback fb;
  fb.stylus = {9, -5, 1};
  ContactModel out;
  stage.refresh(0.1, fb, 1, out);
  ASSERT_TRUE(prepare_contact_model(out));
  EXPECT_FALSE(out.roark_valid);  // no plate given
  stage.set_roark(roark_plate_of(scene));
  stage.refresh(0.2, fb, 2, out);
  ASSERT_TRUE(prepare_contact_model(out));
  ASSERT_EQ(out.paper_vertex.size(), 47u);
  const mesh::TetMesh& m = stage.model().mesh();
  std::vector<int> expect = m.set("dots");
  expect.insert(expect.end(), m.set("rim").begin(), m.set("rim").end());
  for (std::size_t i = 0; i < 47; ++i) {
    const int v = out.paper_vertex[i];
    EXPECT_EQ(out.surface.node_ids[static_cast<std::size_t>(v)], expect[i]);
    EXPECT_EQ(out.paper_nodes[i], out.surface.positions[static_cast<std::size_t>(v)]);
  }
  ASSERT_TRUE(out.roark_valid);
  const fem::Plate plate{scene.material.E, scene.material.nu, scene.membrane.radius,
                         scene.membrane.thickness};
  const double p = std::hypot(9.0, 5.0), y = 0.7;
  EXPECT_NEAR(1 / out.roark_compliance, fem::roark_force_from_deflection(y, p, plate) / y,
              1e-9 / out.roark_compliance);
  // A rim node: the plate is rigid there (held at 0.95 a, far stiffer than the centre).
  EXPECT_LT(out.paper_roark_compliance[46], 0.02 * out.roark_compliance);
}

TEST(FemStage, CachedStiffnessIsTheStiffnessOfAFreshLocalModel) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  FemMembraneStage stage(scene, beating_rim(scene.membrane.radius), 6);
  ContactFeedback fb;
  fb.stylus = {6, 4, 1};
  ContactModel out;
  for (int k = 0; k < 3; ++k) stage.refresh(0.1 + k / 30.0, fb, k + 1, out);  // same set: cached
  EXPECT_GE(stage.condenser().hits(), 2u);
  const fem::LocalModel fresh =
      fem::make_local_model(stage.model(), stage.state(), stage.contact(), stage.loads(), out.local.time);
  const int n = 3 * fresh.count;
  ASSERT_EQ(out.local.count, fresh.count);
  EXPECT_LT((out.local.stiffness - fresh.stiffness).norm(), 1e-9 * fresh.stiffness.norm());
  EXPECT_LT((out.local.u0.head(n) - fresh.u0.head(n)).norm(), 1e-12 + 1e-9 * fresh.u0.head(n).norm());
  EXPECT_LT((out.local.f0.head(n) - fresh.f0.head(n)).norm(), 1e-12);
}

TEST(FemVisionStage, LocalModelEqualsAFullResolveWithTheTrackedNodesPrescribed) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  const mesh::TetMesh m = mesh::make_mesh(scene);
  const std::vector<int>& dots = m.set("dots");
  const std::vector<int>& clamp = m.set("clamp");
  FemVisionStage stage(m, scene.material, clamp, dots, 6, "test");
  // Tracked frames: the dots moved by the bulge (an analytic field, not the FEM), with noise.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.02);
  auto frame_at = [&](double t, std::uint64_t k) {
    TrackedFrame f;
    f.time = t;
    f.sequence = k;
    f.valid = true;
    const auto field = beating_bulge(scene.membrane.radius, 1.5, t, 1.2);
    for (int node : dots) {
      const Eigen::Vector3d x = m.nodes.row(node).transpose();
      f.points.push_back(x + field(x.x(), x.y()) +
                         (k ? Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) : Eigen::Vector3d::Zero()));
      f.point_valid.push_back(1);
    }
    return f;
  };
  ContactFeedback fb;
  fb.stylus = {4, 3, 1};
  ContactModel out;
  ASSERT_TRUE(stage.update(frame_at(0, 0), fb, 1, out));  // the reference shape
  std::normal_distribution<double> N(0, 0.3);
  double worst = 0;
  for (int k = 1; k <= 4; ++k) {
    const TrackedFrame f = frame_at(0.1 * k, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(stage.update(f, fb, static_cast<std::uint64_t>(k + 1), out));
    ASSERT_TRUE(prepare_contact_model(out));
    const std::vector<int>& c = stage.contact();
    fem::Constraints cons;
    cons.clamp(clamp);
    for (std::size_t i = 0; i < dots.size(); ++i)
      cons.prescribe(dots[i], f.points[i] - frame_at(0, 0).points[i]);
    const int n = 3 * out.local.count;
    fem::LocalModel::Vector u = out.local.u0, force;
    for (int i = 0; i < n; ++i) u[i] += N(rng);
    for (int i = 0; i < out.local.count; ++i)
      cons.prescribe(c[static_cast<std::size_t>(i)], u.segment<3>(3 * i));
    fem::FemModel full(m, scene.material, cons);
    fem::FemState st = full.make_state();
    full.solve(cons, st);
    Eigen::VectorXd ref(n);
    for (int i = 0; i < out.local.count; ++i)
      ref.segment<3>(3 * i) = st.reaction.segment<3>(3 * c[static_cast<std::size_t>(i)]);
    out.local.force(u, force);
    worst = std::max(worst, (force.head(n) - ref).norm() / ref.norm());
    fb.contact = true;
    fb.triangle = closest_point(out.surface, fb.stylus, 1e9).triangle;
    fb.bary = Eigen::Vector3d(0.2, 0.5, 0.3);
  }
  std::printf("vision-driven local model vs full re-solve: worst relative error %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
  // A frame with an absurd jump (a dot 8 mm off) is flagged: update() refuses it.
  TrackedFrame bad = frame_at(0.5, 9);
  bad.points[3].z() += 8;
  const Eigen::VectorXd before = stage.solver().state().u;
  EXPECT_FALSE(stage.update(bad, fb, 9, out));
  EXPECT_EQ((stage.solver().state().u - before).norm(), 0.0);
  EXPECT_EQ(stage.flagged(), 1u);
  // A frame whose point count does not match the tracked set is an error, not a silent answer.
  TrackedFrame short_frame = frame_at(0.5, 10);
  short_frame.points.pop_back();
  short_frame.point_valid.pop_back();
  EXPECT_THROW(stage.update(short_frame, fb, 10, out), std::runtime_error);
}

vision::StereoRig scene_rig(const mesh::Scene& scene) { return vision::read_rig(scene.rig); }

TEST(VisionStage, DotTrackerOnTheTwinsBeatingMembraneRecoversTheTruth) {
  const mesh::Scene scene = mesh::load_scene("membrane", {});
  const vision::StereoRig rig = scene_rig(scene);
  const int n = 6;
  StereoLoop loop = render_beating_membrane(scene, rig, n, 30, 1.5, 1, nullptr);
  ASSERT_EQ(loop.frames.size(), static_cast<std::size_t>(n));
  DotTrackedFrames source(rig, scene.membrane.dots, loop);
  std::vector<double> err;
  int valid = 0, total = 0;
  for (int k = 0; k < 2 * n; ++k) {  // twice round the loop: the wrap-around is tracked too
    TrackedFrame f;
    source.track(static_cast<std::uint64_t>(k), k / 30.0, f);
    vision::TwinMembrane tm;
    tm.radius = scene.membrane.radius;
    tm.dots = scene.membrane.dots;
    tm.displacement = beating_bulge(scene.membrane.radius, 1.5, (k % n) / 30.0, 30.0 / n);
    const std::vector<Eigen::Vector3d> truth = vision::MembraneSurface(tm).dot_positions();
    ASSERT_EQ(f.points.size(), truth.size());
    EXPECT_TRUE(f.valid);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      ++total;
      if (!f.point_valid[i]) continue;
      ++valid;
      err.push_back((f.points[i] - truth[i]).squaredNorm());
    }
  }
  double sum = 0;
  for (double e : err) sum += e;
  const double rms = std::sqrt(sum / static_cast<double>(err.size()));
  std::printf("dot tracker on the session's twin loop: %d of %d valid, 3-D RMS %.4f mm\n", valid, total, rms);
  EXPECT_GT(valid, total * 9 / 10);
  EXPECT_LT(rms, 0.1);
}

TEST(VisionStage, FramesTheTrackerFlagsKeepTheLastGoodModelInARealSession) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  const vision::StereoRig rig = scene_rig(scene);
  StereoLoop loop = render_beating_membrane(scene, rig, 10, 30, 1.5, 1, nullptr);
  // Frames 4..6 of every beat are black (the camera covered): no dot is seen there.
  for (int k = 4; k <= 6; ++k) {
    loop.frames[static_cast<std::size_t>(k)].left.setTo(0);
    loop.frames[static_cast<std::size_t>(k)].right.setTo(0);
  }
  DotTrackedFrames source(rig, scene.membrane.dots, loop);
  const mesh::TetMesh m = mesh::make_mesh(scene);
  FemVisionStage stage(m, scene.material, m.set("clamp"), m.set("dots"), 6, "test");
  InputDevice dev(1e-3);
  dev.set_pose({3, 2, -1.5});
  SessionConfig cfg;
  cfg.duration = 2.0;
  SessionRunner runner(dev, stage, cfg, &source);
  runner.start();
  std::vector<std::pair<std::uint64_t, bool>> seen;  // model sequence at each snapshot, frame flagged
  SessionSnapshot snap;
  while (runner.running()) {
    if (runner.snapshot(snap)) seen.emplace_back(snap.model_sequence, snap.watchdog);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const SessionSummary s = runner.wait();
  std::printf("tracked session: %llu frames, %llu flagged, %llu models rejected, %llu solves, %llu trips\n",
              static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.frames_invalid),
              static_cast<unsigned long long>(s.models_rejected), static_cast<unsigned long long>(s.solves),
              static_cast<unsigned long long>(s.timing.watchdog_trips));
  EXPECT_GE(s.frames, 40u);
  EXPECT_GE(s.frames_invalid, 12u);  // 3 of every 10 frames, by the tracker itself
  EXPECT_LE(s.frames_invalid, s.frames / 2);
  EXPECT_GE(s.models_rejected, 1u);
  EXPECT_EQ(s.timing.nonfinite, 0u);
  // Each black stretch is 0.1 s, under the 200 ms watchdog: the last good model stays in force and
  // the force with it. (A stall of the loaded machine on top of one may still trip it, not on all.)
  EXPECT_LT(s.timing.watchdog_trips, s.frames_invalid / 3);
  // The dots were re-acquired after every black stretch: models kept coming to the end.
  ASSERT_GE(seen.size(), 10u);
  EXPECT_GT(seen.back().first, seen[seen.size() / 2].first);
  EXPECT_THAT(s.vision, ::testing::HasSubstr("dot tracker"));
}

// A real 1.6 s session on the FEM membrane, its modes switched through SessionRunner while the
// stylus presses (as the viewer's c and f keys do): the per-tick CSV's mode columns show each
// switch, the summary counts them, and no logged force steps beyond the safety rate limit.
TEST(FemStage, SessionSwitchesModesThroughTheRunner) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  FemMembraneStage stage(
      scene, [](const Eigen::Vector3d&, double) { return Eigen::Vector3d::Zero(); }, 6);
  stage.set_roark(roark_plate_of(scene));
  InputDevice dev(1e-3);
  dev.set_pose({11, 5, -1.0});  // inside the dot lattice, pressed 1 mm
  SessionConfig cfg;
  cfg.duration = 1.6;
  cfg.log = std::filesystem::temp_directory_path() / ("beatsim_modes_" + std::to_string(::getpid()) + ".csv");
  cfg.pipeline.paper_eps = 0.3;
  SessionRunner runner(dev, stage, cfg);
  runner.start();
  const double t0 = monotonic_seconds();
  auto at = [&](double t) {
    while (monotonic_seconds() - t0 < t) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  };
  at(0.7);
  EXPECT_TRUE(runner.set_force_source(ForceSource::roark));
  at(1.0);
  EXPECT_TRUE(runner.set_collision(CollisionMode::paper));
  at(1.3);
  EXPECT_TRUE(runner.set_force_source(ForceSource::fem));
  const SessionSummary s = runner.wait();
  EXPECT_EQ(s.collision_start, "robust");
  EXPECT_EQ(s.force_start, "fem");
  EXPECT_EQ(s.collision_end, "paper");
  EXPECT_EQ(s.force_end, "fem");
  EXPECT_EQ(s.mode_switches, 3u);
  std::ifstream csv(cfg.log);
  std::string line;
  std::getline(csv, line);
  ASSERT_THAT(line, ::testing::EndsWith(",paper_collision,roark_force"));
  std::vector<std::string> modes;
  double prev_t = -1, excess = 0;
  Eigen::Vector3d prev_f = Eigen::Vector3d::Zero();
  int contact_after_press = 0, rows_after_press = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    ASSERT_EQ(c.size(), 22u);
    const double t = std::stod(c[0]);
    const Eigen::Vector3d f(std::stod(c[9]), std::stod(c[10]), std::stod(c[11]));
    if (prev_t >= 0)
      excess = std::max(excess, (f - prev_f).norm() - cfg.pipeline.safety.rate_limit * (t - prev_t) - 1e-4);
    prev_t = t;
    prev_f = f;
    const std::string mode = c[20] + "+" + c[21];
    if (modes.empty() || modes.back() != mode) modes.push_back(mode);
    if (t > 0.6) {
      ++rows_after_press;
      contact_after_press += c[7] == "1";
    }
  }
  std::filesystem::remove(cfg.log);
  // paper_collision + roark_force: robust+fem, robust+roark, paper+roark, paper+fem.
  EXPECT_EQ(modes, (std::vector<std::string>{"0+0", "0+1", "1+1", "1+0"}));
  EXPECT_LE(excess, 0.0);  // the CSV's 5 decimals allow the 1e-4 N above
  EXPECT_GT(contact_after_press, rows_after_press * 9 / 10);
}

TEST(VisionStage, SsdTrackerOnTheTwinsBeatingHeartRecoversTheTruth) {
  const mesh::Scene scene = mesh::load_scene("heart_patch", {});
  const vision::StereoRig rig = scene_rig(scene);
  const mesh::TetMesh m = mesh::make_mesh(scene);
  std::vector<Eigen::Vector2d> uv;
  for (int node : m.set("tracked")) uv.emplace_back(m.nodes(node, 0), m.nodes(node, 1));
  ASSERT_GE(uv.size(), 10u);
  const int n = 25;  // one beat at 1.2 Hz and 30 fps, as the session plays it
  std::vector<Eigen::Vector2d> seeds;
  StereoLoop loop = render_beating_heart(scene, rig, n, 30, 1, uv, seeds, nullptr);
  ASSERT_EQ(seeds.size(), uv.size());
  SsdTrackedFrames source(rig, seeds, loop);
  const vision::HeartPatchShape shape{scene.heart.length, scene.heart.width, scene.heart.dome_height};
  const auto texture = std::make_shared<const vision::HeartTexture>(shape, 7);
  vision::BeatingMotion beat;
  beat.heart_rate = 30.0 / n;
  beat.respiration_amplitude = 0;
  double sum = 0, sum_inner = 0;
  int valid = 0, total = 0, valid_inner = 0;
  Eigen::VectorXd worst = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(uv.size()));
  TrackedFrame f;
  for (int k = 0; k < n + 5; ++k) {  // round the loop and over the wrap-around
    source.track(static_cast<std::uint64_t>(k), k / 30.0, f);
    const vision::HeartSurface truth(texture, beat.state(shape, (k % n) / 30.0));
    EXPECT_TRUE(f.valid);
    for (std::size_t i = 0; i < uv.size(); ++i) {
      ++total;
      if (!f.point_valid[i]) continue;
      ++valid;
      const double e = (f.points[i] - truth.position(uv[i])).norm();
      sum += e * e;
      if (uv[i].norm() < 15) sum_inner += e * e, ++valid_inner;
      worst[static_cast<Eigen::Index>(i)] = std::max(worst[static_cast<Eigen::Index>(i)], e);
    }
  }

  const double rms = std::sqrt(sum / valid), rms_inner = std::sqrt(sum_inner / valid_inner);
  std::printf(
      "SSD tracker on the session's heart loop: %d of %d valid, 3-D RMS %.4f mm, worst point %.2f mm "
      "(within 15 mm of the centre: %.4f mm)\n",
      valid, total, rms, worst.maxCoeff(), rms_inner);
  // Measured: the central points track to ~0.1 mm; points towards the rim, seen obliquely on the
  // dome, drift up to 2 mm (a limit of the 20 px templates there, reported to vision). The bound
  // on all points keeps that drift from growing unnoticed.
  EXPECT_GT(valid, total * 7 / 10);
  EXPECT_LT(rms_inner, 0.3);
  EXPECT_LT(rms, 1.0);
}

}  // namespace
}  // namespace beatsim::session
