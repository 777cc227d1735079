// Images through the SSD correlation tracker (vision/ssd_tracker.hpp): seeded at the image centre
// on the decoded image, then followed into a shifted copy, as the heart experiments feed it.
#include "tests/fuzz/image_support.hpp"
#include "vision/ssd_tracker.hpp"

namespace beatsim::fuzz {

void ssd_image(const std::uint8_t* data, std::size_t size) {
  const cv::Mat img = decode_grey(data, size);
  if (img.empty()) return;
  const Eigen::Vector2d seed(0.5 * fuzz_rig().image_width, 0.5 * fuzz_rig().image_height);
  vision::SsdTracker tracker(fuzz_rectifier());
  if (img.size() != cv::Size(fuzz_rig().image_width, fuzz_rig().image_height)) {
    try {
      tracker.init(img, img, seed);
      throw Finding("the SSD tracker accepted an image of the wrong size");
    } catch (const std::invalid_argument&) {
    }
  }
  const cv::Mat left = at_rig_size(img);
  cv::Mat right, next;
  cv::warpAffine(left, right, cv::Mat(cv::Matx23d(1, 0, -12, 0, 1, 0)), left.size());
  cv::warpAffine(left, next, cv::Mat(cv::Matx23d(1, 0, 2, 0, 1, 1)), left.size());
  try {
    const vision::TrackedPoint& first = tracker.init(left, right, seed);
    require_finite(first.world, "the SSD point of the first frame");
    for (int k = 0; k < 3; ++k)
      require_finite(tracker.track(k % 2 ? left : next, right).world, "a tracked SSD point");
  } catch (const std::invalid_argument&) {
    // a seed too near the border or a flat template is refused with a message: fine
  }
}

}  // namespace beatsim::fuzz
