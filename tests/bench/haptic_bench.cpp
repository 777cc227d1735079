// Haptic hot paths: one servo tick's compute (collision + rendering + safety), the collision
// queries, and the local model's evaluation. Run: build/dev/tests/bench/haptic_bench
#include <benchmark/benchmark.h>

#include <numbers>

#include "haptic/collision.hpp"
#include "haptic/collision_paper.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/synthetic_membrane.hpp"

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

}  // namespace
}  // namespace beatsim::haptic

BENCHMARK_MAIN();
