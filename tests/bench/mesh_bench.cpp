// Meshing speed: the default membrane (linear, quadratic, refined) and the heart patch at the size
// the FEM benchmark needs (>= 100 000 linear tets). Counters: nodes, tets, min dihedral angle.
#include <benchmark/benchmark.h>

#include "mesh/heart_patch.hpp"
#include "mesh/membrane.hpp"
#include "mesh/quality.hpp"
#include "mesh/surface.hpp"

namespace {

using namespace beatsim::mesh;

void report(benchmark::State& state, const TetMesh& m) {
  state.counters["nodes"] = m.node_count();
  state.counters["tets"] = m.tet_count();
  state.counters["min_dihedral_deg"] = dihedral_range(m).min_deg;
  state.counters["max_radius_edge"] = max_radius_edge_ratio(m);
}

void BM_Membrane(benchmark::State& state) {
  Scene s = load_scene("membrane");
  s.mesh.order = static_cast<int>(state.range(0));
  s.mesh.refine = static_cast<int>(state.range(1));
  TetMesh m;
  for (auto _ : state) {
    m = make_membrane_mesh(s);
    benchmark::DoNotOptimize(m.nodes.data());
  }
  report(state, m);
}
BENCHMARK(BM_Membrane)
    ->ArgNames({"order", "refine"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond);

void BM_HeartPatch(benchmark::State& state) {
  Scene s = load_scene("heart_patch");
  s.mesh.order = 1;
  s.mesh.edge_length = static_cast<double>(state.range(0)) / 10.0;  // mm
  TetMesh m;
  for (auto _ : state) {
    m = make_heart_patch_mesh(s);
    benchmark::DoNotOptimize(m.nodes.data());
  }
  report(state, m);
}
BENCHMARK(BM_HeartPatch)
    ->ArgName("edge_length_x10")
    ->Arg(40)
    ->Arg(20)
    ->Arg(16)
    ->Unit(benchmark::kMillisecond);

void BM_BoundarySurface(benchmark::State& state) {
  const TetMesh m = make_membrane_mesh(load_scene("membrane"));
  for (auto _ : state) {
    Surface s = boundary_surface(m);
    benchmark::DoNotOptimize(s.node_ids.data());
  }
  state.counters["tets"] = m.tet_count();
}
BENCHMARK(BM_BoundarySurface)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
