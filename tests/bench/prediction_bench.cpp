// tests/bench/prediction_bench.cpp: per-frame cost of the estimators that run once per camera
// frame beside the FEM: the autoregressive predictor (refit + one-frame prediction; the 30 Hz
// budget is 33 ms) and the Roark fit to the 31 dots of the paper's membrane.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "fem/roark_fit.hpp"
#include "vision/predictors.hpp"

namespace {

Eigen::Vector3d beat(double t) {
  const double w = 2 * std::numbers::pi * 1.2 * t;
  return {std::sin(w) + 0.3 * std::sin(2 * w), 0.5 * std::cos(w), 2 * std::sin(0.5 * w) + std::sin(3 * w)};
}

void BM_AutoregressiveObserveAndPredict(benchmark::State& state) {
  beatsim::vision::AutoregressiveSettings s;
  s.cross_axes = state.range(0) != 0;
  beatsim::vision::AutoregressivePredictor p(s);
  int i = 0;
  for (; i < 16 * 30; ++i) p.observe(i / 30.0, beat(i / 30.0));  // a full window
  for (auto _ : state) {
    p.observe(i / 30.0, beat(i / 30.0));
    benchmark::DoNotOptimize(p.predict((i + 1) / 30.0));
    ++i;
  }
  state.SetLabel(s.cross_axes ? "vector AR, order 20, 16 s window" : "per-axis AR, order 20, 16 s window");
}
BENCHMARK(BM_AutoregressiveObserveAndPredict)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_RoarkFit31Dots(benchmark::State& state) {
  const beatsim::fem::Plate plate;
  Eigen::MatrixX2d dots(31, 2);
  int k = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -3; j <= 3; ++j)
      if (std::hypot(15.0 * i, 10.0 * j) < 39) dots.row(k++) << 15.0 * i, 10.0 * j;
  Eigen::VectorXd y(31);
  for (int n = 0; n < 31; ++n)
    y(n) = beatsim::fem::roark_deflection(2.0, {6, -4}, dots.row(n).transpose(), plate);
  for (auto _ : state) benchmark::DoNotOptimize(beatsim::fem::fit_roark(dots, y, {}, plate));
}
BENCHMARK(BM_RoarkFit31Dots)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
