// Peer timing: the same linear problem (the default membrane, clamped rim, a bonded rigid tip of
// the scene's radius pushed 5 mm at the centre) solved by beatsim's FEM (fem::FemModel: assembly,
// CHOLMOD factorisation, one solve, reactions) and by CalculiX (deck written, ccx run without the
// cache, .dat read) on its own quadratic-hexahedron mesh of the DOF count nearest beatsim's.
//   build/release/tests/bench/reference_bench
// BM_PeerTiming prints the ratio calculix_s / fem_s (one run each, single-threaded ccx). The
// machine is shared: figures taken under load say so.
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "apps/reference/reference.hpp"
#include "fem/constraints.hpp"
#include "fem/model.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"

namespace beatsim {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct FemRun {
  double force_N = 0;
  int dofs = 0;
};

const mesh::Scene& scene() {
  static const mesh::Scene s = mesh::load_scene("membrane");
  return s;
}

const mesh::TetMesh& fem_mesh() {
  static const mesh::TetMesh m = mesh::make_mesh(scene());
  return m;
}

FemRun fem_solve(double depth) {
  const mesh::TetMesh& m = fem_mesh();
  fem::Constraints bc;
  bc.clamp(m.set("clamp"));
  for (int n : m.set("indenter")) bc.prescribe(n, {0, 0, -depth});
  const fem::FemModel model(m, scene().material, bc);
  fem::FemState s = model.make_state();
  model.solve(bc, s);
  FemRun r;
  for (int n : m.set("indenter")) r.force_N -= s.reaction(3 * n + 2);
  r.dofs = model.dof_count();
  return r;
}

// The reference level whose 3 x node count is nearest beatsim's DOF count.
reference::ReferenceProblem peer_problem(int fem_dofs) {
  reference::ReferenceProblem p = reference::membrane_problem(scene());
  p.levels = {5.0};
  int best = 1;
  double best_gap = 1e300;
  for (int level = 1; level <= 4; ++level) {
    p.mesh_level = level;
    const double gap = std::abs(3.0 * reference::half_disc_mesh(p).nodes.rows() - fem_dofs);
    if (gap < best_gap) best_gap = gap, best = level;
  }
  p.mesh_level = best;
  return p;
}

reference::ReferenceResult ccx_solve(const reference::ReferenceProblem& p) {
  reference::RunOptions o;
  o.cache_dir = std::filesystem::temp_directory_path() / ("beatsim-peer-" + std::to_string(::getpid()));
  std::filesystem::remove_all(o.cache_dir);  // never a cache hit
  auto r = reference::solve(p, o);
  std::filesystem::remove_all(o.cache_dir);
  return r;
}

void BM_FemLinearRigidTip(benchmark::State& state) {
  fem_mesh();
  FemRun r;
  for (auto _ : state) r = fem_solve(5.0);
  state.counters["dofs"] = r.dofs;
  state.counters["force_N"] = r.force_N;
}
BENCHMARK(BM_FemLinearRigidTip)->Unit(benchmark::kSecond)->Iterations(2);

void BM_CalculixLinearRigidTip(benchmark::State& state) {
  const auto p = peer_problem(fem_solve(5.0).dofs);
  reference::ReferenceResult r;
  for (auto _ : state) r = ccx_solve(p);
  state.counters["dofs"] = 3.0 * static_cast<double>(r.mesh->nodes.rows());
  state.counters["force_N"] = r.rows.back().force_N;
  state.counters["level"] = p.mesh_level;
}
BENCHMARK(BM_CalculixLinearRigidTip)->Unit(benchmark::kSecond)->Iterations(2);

void BM_PeerTiming(benchmark::State& state) {
  fem_mesh();
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const FemRun f = fem_solve(5.0);
    const double fem_s = seconds_since(t0);
    const auto p = peer_problem(f.dofs);
    t0 = std::chrono::steady_clock::now();
    const auto c = ccx_solve(p);
    const double ccx_s = seconds_since(t0);
    state.counters["fem_s"] = fem_s;
    state.counters["calculix_s"] = ccx_s;
    state.counters["calculix_over_fem"] = ccx_s / fem_s;
    state.counters["fem_dofs"] = f.dofs;
    state.counters["calculix_dofs"] = 3.0 * static_cast<double>(c.mesh->nodes.rows());
    state.counters["fem_force_N"] = f.force_N;
    state.counters["calculix_force_N"] = c.rows.back().force_N;
  }
}
BENCHMARK(BM_PeerTiming)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace beatsim
BENCHMARK_MAIN();
