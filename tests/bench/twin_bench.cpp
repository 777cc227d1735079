// Digital twin render speed: one 640 x 480 stereo pair per iteration (both cameras), on one
// thread (cv::setNumThreads(1)) and with OpenCV's default thread pool.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"
#include "vision/twin/rig.hpp"

namespace {

using namespace beatsim::vision;

TwinMembrane dotted_membrane() {
  TwinMembrane m;
  for (int j = 3; j >= -3; --j)
    for (int i = -2; i <= 2; ++i)
      if (std::hypot(15.0 * i, 10.0 * j) < 39) m.dots.emplace_back(15.0 * i, 10.0 * j);
  m.displacement = [](double x, double y) {
    const double q = 1 - (x * x + y * y) / (39.0 * 39.0);
    return Eigen::Vector3d(0, 0, -5 * q * q);
  };
  return m;
}

void BM_MembranePair(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(1)));
  Imaging im;
  im.supersample = static_cast<int>(state.range(0));
  const TwinRenderer renderer(make_twin_rig({}), im);
  const MembraneSurface surface(dotted_membrane());
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(surface, ++seed));
  state.SetLabel(std::to_string(im.supersample) + "x" + std::to_string(im.supersample) + " samples, " +
                 (state.range(1) == 1 ? "1 thread" : "default threads"));
  cv::setNumThreads(-1);
}
BENCHMARK(BM_MembranePair)->Args({2, 1})->Args({3, 1})->Args({3, 0})->Unit(benchmark::kMillisecond);

void BM_HeartPair(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(1)));
  Imaging im;
  im.supersample = static_cast<int>(state.range(0));
  const TwinRenderer renderer(make_twin_rig({}), im);
  const auto tex = std::make_shared<const HeartTexture>(HeartPatchShape{});
  const BeatingMotion beat;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    const HeartSurface surface(tex, beat.state(HeartPatchShape{}, 0.03 * static_cast<double>(seed)));
    benchmark::DoNotOptimize(renderer.render(surface, ++seed));
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_HeartPair)->Args({2, 1})->Args({3, 1})->Unit(benchmark::kMillisecond);

void BM_RendererSetup(benchmark::State& state) {
  cv::setNumThreads(1);
  Imaging im;
  im.supersample = 3;
  const StereoRig rig = make_twin_rig({});
  for (auto _ : state) benchmark::DoNotOptimize(TwinRenderer(rig, im));
  cv::setNumThreads(-1);
}
BENCHMARK(BM_RendererSetup)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
