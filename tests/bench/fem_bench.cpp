// FEM speed figures. Run single-threaded for the "one core" figures:
//   OMP_NUM_THREADS=1 build/dev/tests/bench/fem_bench
// Figures are benchmark times plus counters (factor bytes, bandwidths, solver ratios, memory).
// GCC 12 reports false null dereferences inside Eigen's sparse solvers' templates at -O3.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <benchmark/benchmark.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "fem/condensation.hpp"
#include "fem/contact_condenser.hpp"
#include "fem/model.hpp"
#include "fem/vision_driven.hpp"
#include "mesh/heart_patch.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/membrane.hpp"
#include "mesh/scene.hpp"

namespace beatsim::fem {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Membrane {
  mesh::Scene scene = mesh::load_scene("membrane");
  mesh::TetMesh mesh = mesh::make_mesh(scene);
  std::unique_ptr<VisionDrivenSolver> vision, sparse, vision_double;
  Eigen::MatrixX3d d;
  Membrane() {
    VisionDrivenOptions o;
    o.method = FrameMethod::superposition;
    vision = std::make_unique<VisionDrivenSolver>(mesh, scene.material, mesh.node_sets.at("clamp"),
                                                  mesh.node_sets.at("dots"), o);
    o.single_precision = false;
    vision_double = std::make_unique<VisionDrivenSolver>(mesh, scene.material, mesh.node_sets.at("clamp"),
                                                         mesh.node_sets.at("dots"), o);
    o.method = FrameMethod::sparse_solve;
    sparse = std::make_unique<VisionDrivenSolver>(mesh, scene.material, mesh.node_sets.at("clamp"),
                                                  mesh.node_sets.at("dots"), o);
    d = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(mesh.node_sets.at("dots").size()), 3);
    for (Eigen::Index k = 0; k < d.rows(); ++k)
      d(k, 2) =
          -0.5 *
          std::exp(-mesh.nodes.row(mesh.node_sets.at("dots")[static_cast<std::size_t>(k)]).squaredNorm() /
                   400);
  }
};
Membrane& membrane() {
  static Membrane m;
  return m;
}

// Heart patch with >= 100 000 linear tetrahedra.
struct Heart {
  mesh::Scene scene;
  mesh::TetMesh mesh;
  std::unique_ptr<VisionDrivenSolver> vision;
  Eigen::MatrixX3d d;
  Eigen::MatrixXd unit;    // precomputed free-dof response to each tracked dof (superposition)
  Eigen::MatrixXf unit_f;  // the same in float (VisionDrivenOptions::single_precision)
  Eigen::VectorXd u_free, u_con;
  Eigen::VectorXf u_free_f, u_con_f;
  Heart() {
    scene = mesh::load_scene("heart_patch", {"mesh.order=1", "mesh.edge_length=1.7"});
    mesh = mesh::make_heart_patch_mesh(scene);
    const auto& tracked = mesh.node_sets.at("tracked");
    VisionDrivenOptions o;
    o.method = FrameMethod::sparse_solve;  // the superposition is measured by hand below
    vision =
        std::make_unique<VisionDrivenSolver>(mesh, scene.material, mesh.node_sets.at("base"), tracked, o);
    d = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(tracked.size()), 3);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    for (Eigen::Index k = 0; k < d.rows(); ++k)
      for (int i = 0; i < 3; ++i) d(k, i) = U(rng);
    // Unit responses: u_I = -K_II^-1 K_IC e_j for each constrained dof of a tracked node.
    const FemModel& m = vision->model();
    const auto nC = static_cast<Eigen::Index>(m.constrained_dofs().size());
    std::vector<Eigen::Index> cols;
    for (int n : tracked)
      for (int i = 0; i < 3; ++i) cols.push_back(3 * m.constrained_index(n) + i);
    Eigen::MatrixXd B(m.K_IC().rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t j = 0; j < cols.size(); ++j)
      B.col(static_cast<Eigen::Index>(j)) = -m.K_IC().col(cols[j]);
    unit = m.solve_free(B);
    unit_f = unit.cast<float>();
    u_free.setZero(unit.rows());
    u_con.setZero(static_cast<Eigen::Index>(cols.size()));
    u_free_f.setZero(unit.rows());
    (void)nC;
  }
};
Heart& heart() {
  static Heart h;
  return h;
}

// Arg 0: superposition of unit responses in float (the automatic choice), 1: per-frame sparse
// solve, 2: superposition in double.
void BM_MembraneVisionDrivenSolve(benchmark::State& state) {
  Membrane& m = membrane();
  VisionDrivenSolver& v = state.range(0) == 0   ? *m.vision
                          : state.range(0) == 1 ? *m.sparse
                                                : *m.vision_double;
  for (auto _ : state) {
    const VisionFrame& r = v.frame(m.d);
    benchmark::DoNotOptimize(r.total_force);
  }
  const FemModel& model = v.model();
  if (state.range(0) == 1)
    state.counters["trisolve_GBps"] =
        benchmark::Counter(2 * model.factor_bytes() / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["dofs"] = model.dof_count();
  state.counters["tets"] = m.mesh.tet_count();
  state.counters["factor_MB"] = model.factor_bytes() / 1e6;
}
BENCHMARK(BM_MembraneVisionDrivenSolve)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// Float against the sparse double solve on the same frame: the rounding the float storage costs.
void BM_MembraneFloatSuperpositionError(benchmark::State& state) {
  Membrane& m = membrane();
  for (auto _ : state) benchmark::DoNotOptimize(m.vision->frame(m.d).total_force);
  m.sparse->frame(m.d);
  const Eigen::VectorXd& a = m.vision->state().u;
  const Eigen::VectorXd& b = m.sparse->state().u;
  state.counters["field_rel_diff"] = (a - b).norm() / b.norm();
  const Eigen::Vector3d fa = m.vision->frame(m.d).total_force, fb = m.sparse->frame(m.d).total_force;
  state.counters["force_rel_diff"] = (fa - fb).norm() / fb.norm();
}
BENCHMARK(BM_MembraneFloatSuperpositionError)->Iterations(1)->Unit(benchmark::kMillisecond);

// The condensation onto the paper's 47 surface nodes (31 dots + 16 rim nodes).
void BM_CondenseOntoThe47PaperNodes(benchmark::State& state) {
  Membrane& m = membrane();
  std::vector<int> S = m.mesh.node_sets.at("dots");
  for (int n : m.mesh.node_sets.at("rim")) S.push_back(n);
  Constraints bc;
  bc.clamp(m.mesh.node_sets.at("clamp")).clamp(S);
  const FemModel model(m.mesh, m.scene.material, bc);
  std::vector<int> cidx;
  for (int n : S)
    for (int i = 0; i < 3; ++i) cidx.push_back(3 * model.constrained_index(n) + i);
  Eigen::MatrixXd K;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      K = condense(model, S);  // sparse right-hand sides, reach only
    } else {                   // round 1: dense multi-RHS forward solve over the whole factor
      Eigen::MatrixXd KIS(model.K_IC().rows(), static_cast<Eigen::Index>(cidx.size()));
      for (std::size_t j = 0; j < cidx.size(); ++j)
        KIS.col(static_cast<Eigen::Index>(j)) = model.K_IC().col(cidx[j]);
      const Eigen::MatrixXd Y = model.forward_solve_free(KIS);
      K = Y.transpose() * Y;
    }
    benchmark::DoNotOptimize(K.data());
  }
  state.counters["nodes"] = static_cast<double>(S.size());
  state.counters["dofs"] = model.dof_count();
}
BENCHMARK(BM_CondenseOntoThe47PaperNodes)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Iterations(3);

// The 30 Hz session refresh on the default membrane as apps/session/fem_stage.hpp does it: clamp moved,
// a contact load on three top nodes, one solve, then the local model on 6 contact nodes.
//   Arg 0: unchanged contact set, ContactCondenser (cache hit): a solve plus O(|c|^2);
//   Arg 1: a new contact set every refresh, ContactCondenser (miss: sparse compliance solves);
//   Arg 2: a new set every refresh through make_local_model (the call the stage makes today);
//   Arg 3: the local model alone for a new set (sparse compliance), no solve.
void BM_SessionRefresh(benchmark::State& state) {
  Membrane& m = membrane();
  static const FemModel model(m.mesh, m.scene.material, Constraints{}.clamp(m.mesh.node_sets.at("clamp")));
  FemState s = model.make_state();
  // Contact sets: the 6 free top nodes nearest points along a diameter.
  std::vector<std::vector<int>> sets;
  const auto& top = m.mesh.node_sets.at("top");
  for (int k = 0; k < 64; ++k) {
    const Eigen::Vector2d p(-25 + 50.0 * k / 63, 3.0);
    std::vector<std::pair<double, int>> near;
    for (int n : top)
      if (model.constrained_index(n) < 0)
        near.emplace_back((m.mesh.nodes.row(n).head<2>().transpose() - p).norm(), n);
    std::partial_sort(near.begin(), near.begin() + 6, near.end());
    std::vector<int> c;
    for (int i = 0; i < 6; ++i) c.push_back(near[static_cast<std::size_t>(i)].second);
    sets.push_back(c);
  }
  ContactCondenser condenser(model, 16);
  Eigen::VectorXd u_con(static_cast<Eigen::Index>(model.constrained_dofs().size()));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.dof_count());
  const int mode = static_cast<int>(state.range(0));
  std::size_t i = 0;
  LocalModel lm;
  for (auto _ : state) {
    const std::vector<int>& c = sets[mode == 0 ? 0 : i % sets.size()];
    ++i;
    if (mode != 3) {
      const double t = 0.033 * static_cast<double>(i);
      for (Eigen::Index k = 0; k < u_con.size(); k += 3) u_con.segment<3>(k) << 0, 0, 0.5 * std::sin(6 * t);
      f.setZero();
      for (int a = 0; a < 3; ++a) f(3 * c[static_cast<std::size_t>(a)] + 2) = -0.1;
      model.solve(u_con, f, s);
    }
    lm = mode <= 1 ? condenser.local_model(s, c, f, 0) : make_local_model(model, s, c, f, 0);
    benchmark::DoNotOptimize(lm.stiffness.data());
  }
  state.counters["cache_hits"] = static_cast<double>(condenser.hits());
  state.counters["cache_misses"] = static_cast<double>(condenser.misses());
}
BENCHMARK(BM_SessionRefresh)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

void BM_LocalModelForce(benchmark::State& state) {
  Membrane& m = membrane();
  const auto& top = m.mesh.node_sets.at("top");
  std::vector<int> contact;
  for (int n : top)
    if (m.mesh.nodes.row(n).head<2>().norm() < 3 && contact.size() < static_cast<std::size_t>(state.range(0)))
      if (m.vision->model().constrained_index(n) < 0) contact.push_back(n);
  const LocalModel lm = make_local_model(m.vision->model(), m.vision->state(), contact);
  LocalModel::Vector u = LocalModel::Vector::Random() * 0.1, f;
  for (auto _ : state) {
    lm.force(u, f);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  state.counters["contact_nodes"] = lm.count;
}
BENCHMARK(BM_LocalModelForce)->Arg(4)->Arg(12)->Unit(benchmark::kNanosecond);

// Heart patch, one vision-driven frame by a sparse solve (two triangular solves with the factor).
void BM_HeartFrameSparseSolve(benchmark::State& state) {
  Heart& h = heart();
  for (auto _ : state) {
    const VisionFrame& r = h.vision->frame(h.d);
    benchmark::DoNotOptimize(r.total_force);
  }
  const FemModel& model = h.vision->model();
  state.counters["tets"] = h.mesh.tet_count();
  state.counters["dofs"] = model.dof_count();
  state.counters["tracked"] = static_cast<double>(h.mesh.node_sets.at("tracked").size());
  state.counters["factor_MB"] = model.factor_bytes() / 1e6;
  state.counters["K_MB"] = 12.0 * static_cast<double>(model.stiffness().nonZeros()) / 1e6;
  // Triangular-solve bandwidth: the factor is read twice (forward and backward) per solve.
  state.counters["trisolve_GBps"] =
      benchmark::Counter(2 * model.factor_bytes() / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_HeartFrameSparseSolve)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// Heart patch, one frame by superposition of precomputed unit responses: u_I = U d (dense).
// Arg 0: U in double, 1: U in float.
void BM_HeartFrameUnitResponses(benchmark::State& state) {
  Heart& h = heart();
  const bool single = state.range(0) == 1;
  for (Eigen::Index k = 0; k < h.d.rows(); ++k) h.u_con.segment<3>(3 * k) = h.d.row(k).transpose();
  h.u_con_f = h.u_con.cast<float>();
  for (auto _ : state) {
    if (single) {
      h.u_free_f.noalias() = h.unit_f * h.u_con_f;
      h.u_free = h.u_free_f.cast<double>();
    } else {
      h.u_free.noalias() = h.unit * h.u_con;
    }
    benchmark::DoNotOptimize(h.u_free.data());
  }
  const double bytes = (single ? 4.0 : 8.0) * static_cast<double>(h.unit.size());
  state.counters["unit_response_MB"] = bytes / 1e6;
  state.counters["GBps"] = benchmark::Counter(bytes / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  // Check against the sparse solve (exact superposition).
  h.vision->frame(h.d);
  const FemModel& m = h.vision->model();
  double err = 0, ref = 0;
  for (std::size_t k = 0; k < m.free_dofs().size(); ++k) {
    err = std::max(err,
                   std::abs(h.u_free(static_cast<Eigen::Index>(k)) - h.vision->state().u(m.free_dofs()[k])));
    ref = std::max(ref, std::abs(h.vision->state().u(m.free_dofs()[k])));
  }
  state.counters["rel_diff_vs_sparse"] = err / ref;
}
BENCHMARK(BM_HeartFrameUnitResponses)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// CHOLMOD supernodal vs Eigen SimplicialLDLT vs Eigen CG on the same K_II (membrane, heart).
void BM_SolverComparison(benchmark::State& state) {
  const bool use_heart = state.range(0) == 1;
  const FemModel& model = use_heart ? heart().vision->model() : membrane().vision->model();
  const Eigen::SparseMatrix<double>& A = model.K_II();
  Eigen::VectorXd b = Eigen::VectorXd::Random(A.rows()), x;
  double t_chol_factor = 0, t_chol_solve = 0, t_ldlt_factor = 0, t_ldlt_solve = 0, t_cg = 0;
  int cg_iters = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    Constraints bc;
    for (int n : model.constrained_nodes()) bc.prescribe(n, Eigen::Vector3d::Zero());
    const FemModel fresh(model.mesh(), model.material(), bc);  // assembly + analysis + factorisation
    t_chol_factor = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    fresh.solve_free_inplace(b, x);
    t_chol_solve = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
    t_ldlt_factor = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    Eigen::VectorXd y = ldlt.solve(b);
    t_ldlt_solve = seconds_since(t0);
    benchmark::DoNotOptimize(y.data());
    t0 = std::chrono::steady_clock::now();
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg(A);
    cg.setTolerance(1e-8);
    Eigen::VectorXd z = cg.solve(b);
    t_cg = seconds_since(t0);
    cg_iters = static_cast<int>(cg.iterations());
    benchmark::DoNotOptimize(z.data());
  }
  state.counters["dofs"] = static_cast<double>(A.rows());
  state.counters["cholmod_factor_s"] = t_chol_factor;
  state.counters["cholmod_solve_ms"] = 1e3 * t_chol_solve;
  state.counters["ldlt_factor_over_cholmod"] = t_ldlt_factor / t_chol_factor;
  state.counters["ldlt_solve_over_cholmod"] = t_ldlt_solve / t_chol_solve;
  state.counters["cg_solve_over_cholmod_solve"] = t_cg / t_chol_solve;
  state.counters["cg_iterations"] = cg_iters;
}
BENCHMARK(BM_SolverComparison)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

// A STREAM-like copy: this machine's memory bandwidth, the limit for the triangular solves.
void BM_StreamCopy(benchmark::State& state) {
  const std::size_t n = 32u << 20;  // 32 Mi doubles = 256 MB per array
  std::vector<double> a(n, 1.0), b(n, 0.0);
  for (auto _ : state) {
    std::copy(a.begin(), a.end(), b.begin());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.counters["GBps"] = benchmark::Counter(2.0 * 8.0 * static_cast<double>(n) / 1e9,
                                              benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StreamCopy)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace beatsim::fem

BENCHMARK_MAIN();
