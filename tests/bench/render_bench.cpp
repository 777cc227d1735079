// Render benchmarks (run under xvfb-run): frame time of the viewer updating the surface of a
// 100 000-tet heart patch in place, off screen, alone and with a 1 kHz "haptic" thread running;
// and the cost of boundary extraction and .vtu output at that size. Floor: frame <= 33 ms.
// The mesh is the scene's heart patch from mesh::make_mesh (TetGen) with linear tets and the edge
// length that gives >= 100 000 tets; the deformation is the stand-in dent (render/dent_model.hpp).
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <thread>

#include "fem/roark.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/dent_model.hpp"
#include "render/preview_mesh.hpp"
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
  render::DentModel dent{surface, render::DentModel::vertices_of(surface, mesh.node_sets.at("top")), 10.0};
};

const HeartPatch& patch() {
  static const HeartPatch p;
  return p;
}

// update: false renders the same scene again (the cost of drawing alone, for comparison).
void frame_loop(benchmark::State& state, bool haptic_thread, bool update = true) {
  const HeartPatch& p = patch();
  render::ViewerOptions opt;
  opt.offscreen = true;
  opt.width = 1024;
  opt.height = 768;
  opt.scalar_lo = 0;
  opt.scalar_hi = 5;
  opt.safe_force_N = 3;
  render::Viewer viewer(p.surface, opt);
  Eigen::MatrixX3d positions = p.surface.vertices;
  Eigen::VectorXd magnitude = Eigen::VectorXd::Zero(positions.rows());
  const double top_z = p.dent.probe({0, 0, 1e3}).contact.z();

  // A stand-in servo loop: probe the surface and evaluate the Roark force every 1 ms.
  std::atomic<bool> stop{false};
  std::atomic<long> ticks{0};
  std::thread haptic;
  if (haptic_thread)
    haptic = std::thread([&] {
      const fem::Plate plate{27.2, 0.45, 30, 12};
      auto next = std::chrono::steady_clock::now();
      double t = 0;
      while (!stop.load(std::memory_order_relaxed)) {
        const render::Dent d = p.dent.probe(render::scripted_stylus(t, 4.0, top_z, 4.0));
        benchmark::DoNotOptimize(fem::roark_force_from_deflection(d.depth_mm, 0, plate));
        ticks.fetch_add(1, std::memory_order_relaxed);
        t += 1e-3;
        next += std::chrono::microseconds(1000);
        std::this_thread::sleep_until(next);
      }
    });

  double t = 0;
  for (int warm = 0; warm < 3; ++warm) viewer.render();
  const auto start = std::chrono::steady_clock::now();
  const long ticks_at_start = ticks.load();
  // CPU time of the whole process (our thread and the GL driver's, llvmpipe under Xvfb): on a
  // shared machine the wall time depends on the others' load, the CPU time per frame much less.
  timespec cpu0{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
  for (auto _ : state) {
    if (!update) {
      viewer.render();
      continue;
    }
    const Eigen::Vector3d stylus = render::scripted_stylus(t, 4.0, top_z, 4.0);
    const render::Dent d = p.dent.apply(stylus, positions, magnitude);
    viewer.set_surface(positions, magnitude);
    viewer.set_tool({true, stylus, d.contact, {0, 0, d.depth_mm}, d.contact_flag});
    viewer.set_hud({30, 30, 1000, "bench"});
    viewer.render();
    t += 1.0 / 30;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  timespec cpu1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
  const double cpu = static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) +
                     1e-9 * static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec);
  state.counters["process_cpu_ms_per_frame"] =
      1e3 * cpu / static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
  stop = true;
  if (haptic.joinable()) haptic.join();
  state.counters["tets"] = p.mesh.tet_count();
  state.counters["triangles"] = static_cast<double>(p.surface.triangles.rows());
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  if (haptic_thread) state.counters["haptic_Hz"] = static_cast<double>(ticks.load() - ticks_at_start) / wall;
}

void BM_ViewerFrame_HeartPatch100k(benchmark::State& state) { frame_loop(state, false); }
void BM_ViewerFrame_HeartPatch100k_WithHapticThread(benchmark::State& state) { frame_loop(state, true); }
void BM_ViewerRenderOnly_HeartPatch100k(benchmark::State& state) { frame_loop(state, false, false); }
BENCHMARK(BM_ViewerFrame_HeartPatch100k)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_ViewerRenderOnly_HeartPatch100k)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ViewerFrame_HeartPatch100k_WithHapticThread)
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

}  // namespace

BENCHMARK_MAIN();
