// Images through the dot tracker (vision/dot_tracker.hpp): the decoded image as both views of a
// first frame, then a shifted copy as the next frame, as `beatsim track dots` feeds it.
#include "mesh/scene.hpp"
#include "tests/fuzz/image_support.hpp"
#include "vision/dot_tracker.hpp"

namespace beatsim::fuzz {

void dot_image(const std::uint8_t* data, std::size_t size) {
  const cv::Mat img = decode_grey(data, size);
  if (img.empty()) return;
  static const std::vector<Eigen::Vector2d> layout = mesh::dot_grid(39, 15, 10);
  vision::DotTracker tracker(fuzz_rectifier(), layout);
  if (img.size() != cv::Size(fuzz_rig().image_width, fuzz_rig().image_height)) {
    try {
      tracker.track(img, img);
      throw Finding("the dot tracker accepted an image of the wrong size");
    } catch (const std::invalid_argument&) {
    }
  }
  const cv::Mat frame = at_rig_size(img);
  cv::Mat shifted;
  const cv::Mat shift = cv::Mat(cv::Matx23d(1, 0, 3, 0, 1, -2));
  cv::warpAffine(frame, shifted, shift, frame.size());
  for (const cv::Mat* f : {&frame, static_cast<const cv::Mat*>(&shifted)}) {
    const vision::TrackedNodes& r = tracker.track(*f, *f);
    require(r.points.size() == layout.size(), "the dot tracker lost dots from its result");
    for (const auto& p : r.points) require_finite(p.world, "a tracked dot");
  }
}

}  // namespace beatsim::fuzz
