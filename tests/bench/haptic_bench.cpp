// Haptic hot paths: one servo tick's compute (collision + rendering + safety), the collision
// queries, and the local model's evaluation. Run: build/dev/tests/bench/haptic_bench
#include <benchmark/benchmark.h>

#include <numbers>

#include "apps/session/fem_stage.hpp"
#include "apps/session/vision_stage.hpp"
#include "haptic/collision.hpp"
#include "haptic/collision_paper.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "mesh/make_mesh.hpp"
#include "vision/rig.hpp"

namespace beatsim::haptic {
namespace {

struct Fixture {
  SyntheticMembrane membrane{{.rings = 20, .centre_stiffness = 0.39, .contact_nodes = 12}, beating_rim(39)};
  ContactModel model;
  Fixture() {
    ContactFeedback fb;
    fb.stylus = {4, 3, 0};
    membrane.refresh(0.1, fb, 1, model);
    prepare_contact_model(model);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ServoTickCompute(benchmark::State& state) {
  Fixture& f = fixture();
  HapticPipeline p(phantom_premium_15a_limits(), {}, 1e-3);
  double t = 0;
  int i = 0;
  for (auto _ : state) {
    // Press 2 mm in and slide in a small circle: in contact, walking faces.
    const double a = 2 * std::numbers::pi * (i++ % 1000) / 1000.0;
    const Eigen::Vector3d x(4 + 2 * std::cos(a), 3 + 2 * std::sin(a), i < 5 ? 3.0 : -2.0);
    benchmark::DoNotOptimize(p.step(t, x, &f.model));
    t += 1e-3;
  }
  state.counters["surface_faces"] = f.model.surface.triangle_count();
}
BENCHMARK(BM_ServoTickCompute);

// The same tick in each mode (0 robust+fem, 1 robust+roark, 2 paper+fem, 3 paper+roark) and, for
// arg 4, switching every 50 ticks (always cross-fading: both modes rendered, the worst case).
void BM_ServoTickComputeModes(benchmark::State& state) {
  static ContactModel model = [] {
    ContactModel m = fixture().model;
    const int nv = m.surface.vertex_count();
    for (int k = 0; k < 47; ++k) m.paper_vertex.push_back(k * (nv - 1) / 46);
    m.roark_valid = true;
    m.roark_compliance = 2.0;
    m.paper_roark_compliance.assign(47, 1.5);
    prepare_contact_model(m);
    return m;
  }();
  const int arg = static_cast<int>(state.range(0));
  PipelineConfig pc;
  pc.collision = arg == 2 || arg == 3 ? CollisionMode::paper : CollisionMode::robust;
  pc.force_source = arg == 1 || arg == 3 ? ForceSource::roark : ForceSource::fem;
  HapticPipeline p(phantom_premium_15a_limits(), pc, 1e-3);
  double t = 0;
  int i = 0;
  for (auto _ : state) {
    const double a = 2 * std::numbers::pi * (i % 1000) / 1000.0;
    const Eigen::Vector3d x(4 + 2 * std::cos(a), 3 + 2 * std::sin(a), i < 5 ? 3.0 : -2.0);
    if (arg == 4 && i % 50 == 0) {
      p.set_collision((i / 50) % 2 ? CollisionMode::paper : CollisionMode::robust);
      p.set_force_source((i / 100) % 2 ? ForceSource::roark : ForceSource::fem);
    }
    ++i;
    benchmark::DoNotOptimize(p.step(t, x, &model));
    t += 1e-3;
  }
}
BENCHMARK(BM_ServoTickComputeModes)->DenseRange(0, 4);

void BM_ClosestPointGrid(benchmark::State& state) {
  Fixture& f = fixture();
  int i = 0;
  for (auto _ : state) {
    const double a = 0.01 * (i++ % 600);
    benchmark::DoNotOptimize(closest_point(f.model.surface, {30 * std::cos(a), 30 * std::sin(a), 2.0}, 10.0));
  }
}
BENCHMARK(BM_ClosestPointGrid);

void BM_GodObjectUpdateInContact(benchmark::State& state) {
  Fixture& f = fixture();
  GodObject g;
  g.update(f.model.surface, {4, 3, 3});
  int i = 0;
  for (auto _ : state) {
    const double a = 2 * std::numbers::pi * (i++ % 1000) / 1000.0;
    benchmark::DoNotOptimize(g.update(f.model.surface, {4 + 5 * std::cos(a), 3 + 5 * std::sin(a), -2}));
  }
}
BENCHMARK(BM_GodObjectUpdateInContact);

void BM_PaperCollision47(benchmark::State& state) {
  std::vector<Eigen::Vector3d> nodes, forces;
  for (int j = -3; j <= 3; ++j)
    for (int i = -2; i <= 2; ++i)
      if (225.0 * i * i + 100.0 * j * j < 39.0 * 39.0) nodes.emplace_back(15.0 * i, 10.0 * j, 0);
  for (int k = 0; k < 16; ++k)
    nodes.emplace_back(39 * std::cos(k * std::numbers::pi / 8), 39 * std::sin(k * std::numbers::pi / 8), 0);
  forces.assign(nodes.size(), Eigen::Vector3d(0, 0, 1));
  int i = 0;
  for (auto _ : state) {
    const double a = 0.01 * (i++ % 600);
    benchmark::DoNotOptimize(
        paper_collision(nodes, forces, {20 * std::cos(a), 20 * std::sin(a), -0.1}, 0.05));
  }
}
BENCHMARK(BM_PaperCollision47);

void BM_LocalModelForce(benchmark::State& state) {
  fem::LocalModel m = fixture().model.local;
  m.count = static_cast<int>(state.range(0));
  fem::LocalModel::Vector u = m.u0, f;
  u[2] -= 0.5;
  for (auto _ : state) {
    m.force(u, f);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_LocalModelForce)->Arg(3)->Arg(6)->Arg(12);

void BM_PointLaw(benchmark::State& state) {
  Fixture& f = fixture();
  const SurfacePoint q = closest_point(f.model.surface, {4, 3, 0}, 10);
  for (auto _ : state) benchmark::DoNotOptimize(point_law(f.model, q.triangle, q.bary));
}
BENCHMARK(BM_PointLaw);

void BM_ModelRefreshSynthetic(benchmark::State& state) {
  // The 30 Hz side for the stand-in: full solve, local model, surface grid (producer thread).
  Fixture& f = fixture();
  ContactModel out;
  ContactFeedback fb;
  fb.stylus = {4, 3, 0};
  double t = 0;
  for (auto _ : state) {
    f.membrane.refresh(t += 1.0 / 30, fb, 2, out);
    benchmark::DoNotOptimize(prepare_contact_model(out));
  }
}
BENCHMARK(BM_ModelRefreshSynthetic)->Unit(benchmark::kMillisecond);

// The session's 30 Hz refresh on the default membrane (3 mm tet10): tracked dots as Dirichlet
// conditions by superposition, surface update, local model of 6 contact nodes (stiffness cached
// per set: the stylus stays over the same nodes, as it does while pressing).
struct DefaultMembrane {
  mesh::Scene scene = mesh::load_scene("membrane", {});
  mesh::TetMesh tets = mesh::make_mesh(scene);
  session::FemVisionStage stage{tets, scene.material, tets.set("clamp"), tets.set("dots"), 6, "bench"};
  std::vector<session::TrackedFrame> frames;
  DefaultMembrane() {
    for (int k = 0; k < 8; ++k) {
      session::TrackedFrame f;
      f.time = k / 30.0;
      f.valid = true;
      const auto field = session::beating_bulge(scene.membrane.radius, 1.5, f.time, 30.0 / 8);
      for (int n : tets.set("dots")) {
        const Eigen::Vector3d x = tets.nodes.row(n).transpose();
        f.points.push_back(x + field(x.x(), x.y()));
        f.point_valid.push_back(1);
      }
      frames.push_back(f);
    }
  }
};

DefaultMembrane& default_membrane() {
  static DefaultMembrane m;
  return m;
}

void BM_VisionDrivenRefreshDefaultMembrane(benchmark::State& state) {
  DefaultMembrane& m = default_membrane();
  haptic::ContactFeedback fb;
  fb.stylus = {4, 3, 0.5};
  haptic::ContactModel out;
  std::uint64_t k = 0;
  m.stage.update(m.frames[0], fb, 1, out);
  for (auto _ : state) {
    ++k;
    m.stage.update(m.frames[k % m.frames.size()], fb, k + 1, out);
    benchmark::DoNotOptimize(out.local.u0.data());
  }
  state.counters["nodes"] = m.tets.node_count();
}
BENCHMARK(BM_VisionDrivenRefreshDefaultMembrane)->Unit(benchmark::kMillisecond);

// The same when the stylus moves to new contact nodes every refresh (the contact stiffness is
// computed afresh: fem's sparse compliance solves).
void BM_VisionDrivenRefreshNewContactSet(benchmark::State& state) {
  DefaultMembrane& m = default_membrane();
  haptic::ContactFeedback fb;
  haptic::ContactModel out;
  std::uint64_t k = 0;
  for (auto _ : state) {
    ++k;
    const double a = 0.7 * static_cast<double>(k);
    fb.stylus = {25 * std::cos(a) * std::fmod(0.37 * static_cast<double>(k), 1.0),
                 25 * std::sin(a) * std::fmod(0.37 * static_cast<double>(k), 1.0), 0.5};
    m.stage.update(m.frames[k % m.frames.size()], fb, k + 1, out);
    benchmark::DoNotOptimize(out.local.stiffness.data());
  }
}
BENCHMARK(BM_VisionDrivenRefreshNewContactSet)->Unit(benchmark::kMillisecond);

// One camera frame of the session's vision stage: the dot tracker + triangulation on a stereo
// pair of the twin's beating membrane.
void BM_DotTrackSessionFrame(benchmark::State& state) {
  const mesh::Scene scene = mesh::load_scene("membrane", {});
  const vision::StereoRig rig = vision::read_rig(scene.rig);
  session::DotTrackedFrames source(rig, scene.membrane.dots,
                                   session::render_beating_membrane(scene, rig, 8, 30, 1.5, 2, nullptr));
  session::TrackedFrame f;
  std::uint64_t k = 0;
  for (auto _ : state) {
    source.track(k, static_cast<double>(k) / 30, f);
    ++k;
    benchmark::DoNotOptimize(f.points.data());
  }
}
BENCHMARK(BM_DotTrackSessionFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace beatsim::haptic

BENCHMARK_MAIN();
