// tests/bench/vision_bench.cpp: vision speed figures: the full dot pipeline per stereo
// frame at 640x480 (remap both, detect, associate, match, triangulate), SSD tracking of one point,
// and side by side: our blob stage vs cv::SimpleBlobDetector, our scanline SSD vs cv::matchTemplate
// over the whole right image. One OpenCV thread (the floors are per core).
// Images are drawn here with cv::circle (anti-aliased, sub-pixel) and blurred.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <random>

#include "tests/vision/render_dots.hpp"
#include "vision/camera.hpp"
#include "vision/dot_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/ssd_tracker.hpp"

namespace {

using namespace beatsim::vision;

std::vector<Eigen::Vector2d> layout31() {
  std::vector<Eigen::Vector2d> d;
  for (int j = 3; j >= -3; --j)
    for (int i = -2; i <= 2; ++i)
      if (std::hypot(15.0 * i, 10.0 * j) < 39) d.emplace_back(15.0 * i, 10.0 * j);
  return d;
}

cv::Mat draw(const Camera& cam, const StereoRig& rig, bool right, const std::vector<Eigen::Vector2d>& dots) {
  cv::Mat img(480, 640, CV_8U, cv::Scalar(40));
  for (const auto& d : dots) {
    const Eigen::Vector3d X(d.x(), d.y(), 0);
    const Eigen::Vector2d p = project(cam, right ? world_to_right(rig, X) : world_to_left(rig, X));
    cv::circle(img, cv::Point(static_cast<int>(p.x() * 16), static_cast<int>(p.y() * 16)), 5 * 16,
               cv::Scalar(210), cv::FILLED, cv::LINE_AA, 4);
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
  return img;
}

struct DotScene {
  StereoRig rig = beatsim::vision::test_render::membrane_rig();
  Rectifier rect{rig};
  std::vector<Eigen::Vector2d> dots = layout31();
  cv::Mat left = draw(rig.left, rig, false, dots), right = draw(rig.right, rig, true, dots);
};

void BM_DotPipelineStereoFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  static DotScene s;
  DotTrackerParams params;
  params.track.blob.max_area = 400;
  DotTracker tracker(s.rect, s.dots, params);
  tracker.track(s.left, s.right);
  int valid = 0;
  for (auto _ : state) {
    const TrackedNodes& t = tracker.track(s.left, s.right);
    valid = 0;
    for (const auto& p : t.points) valid += p.valid;
    benchmark::DoNotOptimize(valid);
  }
  state.counters["dots_valid"] = valid;
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DotPipelineStereoFrame)->Unit(benchmark::kMicrosecond);

void BM_RemapBoth(benchmark::State& state) {
  cv::setNumThreads(1);
  static DotScene s;
  cv::Mat l, r;
  for (auto _ : state) {
    s.rect.rectify(Side::left, s.left, l);
    s.rect.rectify(Side::right, s.right, r);
    benchmark::DoNotOptimize(l.data);
  }
}
BENCHMARK(BM_RemapBoth)->Unit(benchmark::kMicrosecond);

// The same with floating-point maps (CV_32FC1 x 2), to show the fixed-point tables are the faster.
void BM_RemapBothFloatMaps(benchmark::State& state) {
  cv::setNumThreads(1);
  static DotScene s;
  const auto& g = s.rect.geometry();
  const auto to_cv = [](const Eigen::MatrixXd& e) {
    cv::Mat m(static_cast<int>(e.rows()), static_cast<int>(e.cols()), CV_64F);
    for (int i = 0; i < m.rows; ++i)
      for (int j = 0; j < m.cols; ++j) m.at<double>(i, j) = e(i, j);
    return m;
  };
  cv::Mat mx[2], my[2];
  cv::initUndistortRectifyMap(to_cv(s.rig.left.K), to_cv(s.rig.left.D).reshape(1, 1), g.R1, g.P1, g.size,
                              CV_32FC1, mx[0], my[0]);
  cv::initUndistortRectifyMap(to_cv(s.rig.right.K), to_cv(s.rig.right.D).reshape(1, 1), g.R2, g.P2, g.size,
                              CV_32FC1, mx[1], my[1]);
  cv::Mat l, r;
  for (auto _ : state) {
    cv::remap(s.left, l, mx[0], my[0], cv::INTER_LINEAR);
    cv::remap(s.right, r, mx[1], my[1], cv::INTER_LINEAR);
    benchmark::DoNotOptimize(l.data);
  }
}
BENCHMARK(BM_RemapBothFloatMaps)->Unit(benchmark::kMicrosecond);

// Blob stage: ours (31 windows around predictions) vs SimpleBlobDetector on the whole image.
void BM_BlobStageOurs(benchmark::State& state) {
  cv::setNumThreads(1);
  static DotScene s;
  cv::Mat l;
  s.rect.rectify(Side::left, s.left, l);
  DotTracker probe(s.rect, s.dots);
  const auto seeds = probe.seeds();
  BlobParams params;
  params.max_area = 400;
  BlobWorkspace ws;
  std::vector<Blob> out;
  size_t found = 0;
  for (auto _ : state) {
    found = 0;
    for (const auto& c : seeds) {
      detect_blobs(l, search_window(c, 80, 8, 4), params, ws, out);
      found += out.size();
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["blobs"] = static_cast<double>(found);
}
BENCHMARK(BM_BlobStageOurs)->Unit(benchmark::kMicrosecond);

void BM_BlobStageSimpleBlobDetector(benchmark::State& state) {
  cv::setNumThreads(1);
  static DotScene s;
  cv::Mat l;
  s.rect.rectify(Side::left, s.left, l);
  cv::SimpleBlobDetector::Params p;
  p.filterByColor = true;
  p.blobColor = 255;
  p.minArea = 6;
  p.maxArea = 400;
  auto det = cv::SimpleBlobDetector::create(p);
  std::vector<cv::KeyPoint> kp;
  for (auto _ : state) {
    det->detect(l, kp);
    benchmark::DoNotOptimize(kp.data());
  }
  state.counters["blobs"] = static_cast<double>(kp.size());
}
BENCHMARK(BM_BlobStageSimpleBlobDetector)->Unit(benchmark::kMicrosecond);

// A textured scene for correlation: blurred noise; the right view is the left shifted by 40 px,
// with a parallel, distortion-free rig so the rectification is the identity.
struct TextureScene {
  StereoRig rig;
  std::unique_ptr<Rectifier> rect;
  cv::Mat left[2], right[2];
  TextureScene() {
    rig.image_width = 640;
    rig.image_height = 480;
    rig.left.K << 800, 0, 320, 0, 800, 240, 0, 0, 1;
    rig.right.K = rig.left.K;
    rig.T << -60, 0, 0;
    rect = std::make_unique<Rectifier>(rig);
    cv::Mat big(520, 720, CV_32F);
    cv::RNG rng(1);
    rng.fill(big, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(big, big, cv::Size(0, 0), 2.0);
    cv::normalize(big, big, 0, 255, cv::NORM_MINMAX);
    big.convertTo(big, CV_8U);
    for (int k = 0; k < 2; ++k) {  // two frames 2 px apart
      left[k] = big(cv::Rect(2 * k, 20, 640, 480)).clone();
      right[k] = big(cv::Rect(40 + 2 * k, 20, 640, 480)).clone();
    }
  }
};

void BM_SsdTrackOnePoint(benchmark::State& state) {
  cv::setNumThreads(1);
  static TextureScene s;
  SsdTracker tracker(*s.rect);
  tracker.init(s.left[0], s.right[0], {320, 240});
  int k = 0, valid = 0;
  for (auto _ : state) {
    k ^= 1;
    valid = tracker.track(s.left[k], s.right[k]).valid;
    benchmark::DoNotOptimize(valid);
  }
  state.counters["valid"] = valid;
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SsdTrackOnePoint)->Unit(benchmark::kMicrosecond);

// Scanline search: ours (one 20-row band over the disparity range) vs matchTemplate over the whole
// right image.
void BM_ScanlineSsdOurs(benchmark::State& state) {
  cv::setNumThreads(1);
  static TextureScene s;
  ScanlineMatch m;
  for (auto _ : state) {
    m = match_along_scanline(s.left[0], s.right[0], {320, 240}, 1, 200);
    benchmark::DoNotOptimize(&m);
  }
  state.counters["x_right"] = m.x_right;  // 280 expected (40 px disparity)
}
BENCHMARK(BM_ScanlineSsdOurs)->Unit(benchmark::kMicrosecond);

void BM_MatchTemplateWholeImage(benchmark::State& state) {
  cv::setNumThreads(1);
  static TextureScene s;
  const cv::Mat templ = s.left[0](cv::Rect(310, 230, 20, 20)).clone();
  cv::Mat scores;
  cv::Point best;
  for (auto _ : state) {
    cv::matchTemplate(s.right[0], templ, scores, cv::TM_SQDIFF);
    cv::minMaxLoc(scores, nullptr, nullptr, &best, nullptr);
    benchmark::DoNotOptimize(best);
  }
  state.counters["x_right"] = best.x + 9.5;
}
BENCHMARK(BM_MatchTemplateWholeImage)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
