// Render benchmarks (run under xvfb-run): frame time of the viewer updating the surface of a
// 100 000-tet heart patch in place, off screen, alone and with the real 1 kHz servo loop
// (haptic::ServoLoop on a scripted device, rendering a synthetic membrane's contact model) in a
// thread beside it; and the cost of boundary extraction and .vtu output at that size.
// Volume output (--vtk): one writer step on the default membrane (fem's stress/strain recovery +
// the .vtu), which bounds the sustainable --vtk-rate, and the model thread's offer() (a copy).
// Floor: frame <= 33 ms. The mesh is the scene's heart patch from mesh::make_mesh (TetGen) with
// linear tets and the edge length that gives >= 100 000 tets; every frame moves every surface
// vertex (a travelling bump computed here: the viewer's cost does not depend on where the
// positions come from). Counters: process CPU per frame (our threads, the servo thread and the
// GL driver's), the viewer thread's own CPU, and the servo loop's measured rate and misses.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <numbers>
#include <thread>
#include <vector>

#ifndef BEATSIM_WITH_VTK
#define BEATSIM_WITH_VTK 1  // this benchmark exists with render only; volume_output.hpp asks for it
#endif
#include "apps/session/volume_output.hpp"
#include "haptic/latest_value.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/scripted_device.hpp"
#include "haptic/servo_loop.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/viewer.hpp"
#include "render/vtk_io.hpp"

namespace {
using namespace beatsim;

mesh::TetMesh heart_patch_100k() {
  mesh::Scene s = mesh::load_scene("heart_patch");
  s.mesh.order = 1;
  s.mesh.edge_length = 2.0;  // mm
  mesh::TetMesh m = mesh::make_mesh(s);
  while (m.tet_count() < 100000) {  // a finer surface if TetGen made fewer
    s.mesh.edge_length *= 0.9;
    m = mesh::make_mesh(s);
  }
  return m;
}

struct HeartPatch {
  mesh::TetMesh mesh = heart_patch_100k();
  render::Surface surface = render::boundary_surface(mesh);
};

const HeartPatch& patch() {
  static const HeartPatch p;
  return p;
}

double seconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The servo loop of a session, on its own thread: a scripted hand circling 2 mm deep on a
// synthetic membrane's contact model, published once.
struct ServoThread {
  haptic::SyntheticMembrane membrane{{.rings = 20, .centre_stiffness = 0.39, .contact_nodes = 12},
                                     haptic::beating_rim(39)};
  haptic::LatestValue<haptic::ContactModel> models;
  haptic::ScriptedDevice device{[](double t) {
                                  const double a = 2 * std::numbers::pi * t;
                                  return Eigen::Vector3d(4 + 5 * std::cos(a), 3 + 5 * std::sin(a),
                                                         t < 0.2 ? 3.0 : -2.0);
                                },
                                1e-3, haptic::phantom_premium_15a_limits(), 16};
  haptic::HapticPipeline pipeline{haptic::phantom_premium_15a_limits(), {}, 1e-3};
  haptic::ServoLoop loop{device, pipeline, models, haptic::ServoConfig{}};
  std::atomic<bool> stop{false};
  std::thread thread;
  ServoThread() {
    haptic::ContactFeedback fb;
    fb.stylus = {4, 3, 0};
    membrane.refresh(0.1, fb, 1, models.back());
    haptic::prepare_contact_model(models.back());
    models.publish();
    device.open();
    thread = std::thread([this] { loop.run(1e6, &stop); });
  }
  void finish() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  ~ServoThread() { finish(); }
};

// update: false renders the same scene again (the cost of drawing alone, for comparison).
void frame_loop(benchmark::State& state, bool servo_thread, bool update = true) {
  const HeartPatch& p = patch();
  render::ViewerOptions opt;
  opt.offscreen = true;
  opt.width = 1024;
  opt.height = 768;
  opt.scalar_lo = 0;
  opt.scalar_hi = 3;
  opt.safe_force_N = 3;
  render::Viewer viewer(p.surface, opt);
  const Eigen::MatrixX3d& rest = p.surface.vertices;
  Eigen::MatrixX3d positions = rest;
  Eigen::VectorXd magnitude = Eigen::VectorXd::Zero(positions.rows());
  std::unique_ptr<ServoThread> servo;
  if (servo_thread) servo = std::make_unique<ServoThread>();

  double t = 0;
  for (int warm = 0; warm < 3; ++warm) viewer.render();
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t ticks_at_start = servo ? servo->loop.ticks() : 0;
  const double cpu0 = seconds(CLOCK_PROCESS_CPUTIME_ID), own0 = seconds(CLOCK_THREAD_CPUTIME_ID);
  std::vector<double> frame_ms;
  frame_ms.reserve(1 << 16);
  auto last = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const auto now = std::chrono::steady_clock::now();
    if (frame_ms.size() < frame_ms.capacity() && now != last)
      frame_ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
    last = now;
    if (!update) {
      viewer.render();
      continue;
    }
    // A 3 mm bump travelling round a 15 mm circle, plus a 1 mm beat of the whole patch.
    const Eigen::Vector3d c(15 * std::cos(t), 15 * std::sin(t), 0);
    const double beat = std::sin(2 * std::numbers::pi * 1.2 * t);
    for (Eigen::Index v = 0; v < rest.rows(); ++v) {
      const double r2 = (rest.row(v).head<2>() - c.head<2>().transpose()).squaredNorm();
      const double dz = beat - 3 * std::exp(-r2 / 128);
      positions(v, 2) = rest(v, 2) + dz;
      magnitude(v) = std::abs(dz);
    }
    viewer.set_surface(positions, magnitude);
    viewer.set_tool({true, c + Eigen::Vector3d(0, 0, 20), c + Eigen::Vector3d(0, 0, 17), {0, 0, 1.2}, true});
    viewer.set_hud({30, 30, 1000, "bench t " + std::to_string(t).substr(0, 5)});
    viewer.render();
    t += 1.0 / 30;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double frames = static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
  state.counters["process_cpu_ms_per_frame"] = 1e3 * (seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0) / frames;
  state.counters["viewer_thread_cpu_ms_per_frame"] = 1e3 * (seconds(CLOCK_THREAD_CPUTIME_ID) - own0) / frames;
  if (servo) {
    state.counters["haptic_Hz"] = static_cast<double>(servo->loop.ticks() - ticks_at_start) / wall;
    servo->finish();
    const haptic::TimingStats st = servo->loop.stats();
    state.counters["haptic_ticks_missed"] = static_cast<double>(st.ticks_missed);
    state.counters["haptic_within_0.2ms"] = st.within_fraction;
  }
  if (frame_ms.size() > 2) {  // frame-to-frame wall time, first interval (the warm-up's end) dropped
    frame_ms.erase(frame_ms.begin());
    std::sort(frame_ms.begin(), frame_ms.end());
    state.counters["frame_ms_p50"] = frame_ms[frame_ms.size() / 2];
    state.counters["frame_ms_p99"] = frame_ms[std::min(frame_ms.size() - 1, frame_ms.size() * 99 / 100)];
  }
  state.counters["tets"] = p.mesh.tet_count();
  state.counters["triangles"] = static_cast<double>(p.surface.triangles.rows());
  state.counters["fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}

void BM_ViewerFrame_HeartPatch100k(benchmark::State& state) { frame_loop(state, false); }
void BM_ViewerFrame_HeartPatch100k_WithServoLoop(benchmark::State& state) { frame_loop(state, true); }
void BM_ViewerRenderOnly_HeartPatch100k(benchmark::State& state) { frame_loop(state, false, false); }
BENCHMARK(BM_ViewerFrame_HeartPatch100k)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_ViewerRenderOnly_HeartPatch100k)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ViewerFrame_HeartPatch100k_WithServoLoop)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3.0);

void BM_BoundarySurface_HeartPatch100k(benchmark::State& state) {
  const HeartPatch& p = patch();
  for (auto _ : state) benchmark::DoNotOptimize(render::boundary_surface(p.mesh));
}
BENCHMARK(BM_BoundarySurface_HeartPatch100k)->Unit(benchmark::kMillisecond);

void BM_WriteVtu_HeartPatch100k(benchmark::State& state) {
  const HeartPatch& p = patch();
  render::VolumeFields f;
  f.displacement = Eigen::MatrixX3d::Constant(p.mesh.node_count(), 3, 0.1);
  f.stress = Eigen::MatrixXd::Constant(p.mesh.tet_count(), 6, 0.01);
  const auto file = std::filesystem::temp_directory_path() / "beatsim_render_bench.vtu";
  for (auto _ : state) render::write_vtu(file, p.mesh, f);
  std::filesystem::remove(file);
}
BENCHMARK(BM_WriteVtu_HeartPatch100k)->Unit(benchmark::kMillisecond);

const mesh::TetMesh& default_membrane() {
  static const mesh::TetMesh m = mesh::make_mesh(mesh::load_scene("membrane"));
  return m;
}

// A dent under the centre (its shape does not change the cost, only that stresses are non-zero).
Eigen::VectorXd dent(const mesh::TetMesh& m) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * m.node_count());
  for (int n = 0; n < m.node_count(); ++n)
    u(3 * n + 2) = -std::exp(-m.nodes.row(n).head<2>().squaredNorm() / 25);
  return u;
}

void BM_VolumeStep_DefaultMembrane(benchmark::State& state) {
  const mesh::TetMesh& m = default_membrane();
  const mesh::Material material = mesh::load_scene("membrane").material;
  const Eigen::VectorXd u = dent(m);
  const auto file = std::filesystem::temp_directory_path() / "beatsim_render_bench_volume.vtu";
  const auto compression = state.range(0) ? render::Compression::lz4 : render::Compression::zlib;
  for (auto _ : state) render::write_vtu(file, m, session::fem_volume_fields(m, material, u), compression);
  state.counters["nodes"] = m.node_count();
  state.counters["tets"] = m.tet_count();
  state.counters["file_MB"] = static_cast<double>(std::filesystem::file_size(file)) / 1e6;
  std::filesystem::remove(file);
}
BENCHMARK(BM_VolumeStep_DefaultMembrane)->Arg(0)->Arg(1)->ArgName("lz4")->Unit(benchmark::kMillisecond);

void BM_VolumeFields_DefaultMembrane(benchmark::State& state) {  // the stress/strain recovery alone
  const mesh::TetMesh& m = default_membrane();
  const mesh::Material material = mesh::load_scene("membrane").material;
  const Eigen::VectorXd u = dent(m);
  for (auto _ : state) benchmark::DoNotOptimize(session::fem_volume_fields(m, material, u));
}
BENCHMARK(BM_VolumeFields_DefaultMembrane)->Unit(benchmark::kMillisecond);

void BM_VolumeOffer_DefaultMembrane(benchmark::State& state) {
  const mesh::TetMesh& m = default_membrane();
  const Eigen::VectorXd u = dent(m);
  const auto dir = std::filesystem::temp_directory_path() / "beatsim_render_bench_offer";
  // The writer waits until the loop is over: only the model thread's side is timed (the copy
  // into a preallocated spare buffer and the queue push).
  std::atomic<bool> go{false};
  render::VolumeRecorder rec(dir, m,
                             [&go](const mesh::TetMesh& mm, const Eigen::VectorXd&) {
                               while (!go) std::this_thread::sleep_for(std::chrono::milliseconds(1));
                               render::VolumeFields f;
                               f.displacement = Eigen::MatrixX3d::Zero(mm.node_count(), 3);
                               return f;
                             },
                             {.rate_hz = 0, .queue = 128});
  double t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(rec.offer(t += 1, u));
  go = true;
  rec.close();  // after the timed loop
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_VolumeOffer_DefaultMembrane)->Unit(benchmark::kMicrosecond)->Iterations(100);

}  // namespace

BENCHMARK_MAIN();
