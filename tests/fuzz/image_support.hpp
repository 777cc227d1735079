// tests/fuzz/image_support.hpp
// What the image targets share: the default rig at quarter resolution (the trackers run at the
// rig's size; a quarter keeps a fuzz run fast), OpenCV on this thread only (its pool's spinning
// threads only slow a fuzzer down), and fuzz bytes decoded the way beatsim reads images.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>

#include "tests/fuzz/fuzz_support.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"

namespace beatsim::fuzz {

inline vision::StereoRig quarter_default_rig() {
  vision::StereoRig rig =
      vision::read_rig(std::filesystem::path(BEATSIM_SOURCE_DIR) / "assets/rigs/default.yaml");
  rig.image_width /= 4;
  rig.image_height /= 4;
  for (vision::Camera* c : {&rig.left, &rig.right}) c->K.topRows<2>() *= 0.25;
  return rig;
}

inline const vision::StereoRig& fuzz_rig() {
  static const vision::StereoRig rig = [] {
    cv::setNumThreads(0);
    return quarter_default_rig();
  }();
  return rig;
}

inline const vision::Rectifier& fuzz_rectifier() {
  static const vision::Rectifier r(fuzz_rig());
  return r;
}

// PNG, BMP, JPEG (any format OpenCV reads) to 8-bit grey, as vision/sequence.cpp reads files;
// empty when OpenCV cannot decode the bytes. Decoded sizes are capped (OPENCV_IO_MAX_IMAGE_PIXELS)
// so that a header claiming a gigapixel image is refused by OpenCV instead of exhausting memory.
inline cv::Mat decode_grey(const std::uint8_t* data, std::size_t size) {
  static const bool capped = ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "16777216", 0) == 0;
  (void)capped;
  if (size == 0) return {};
  const cv::Mat bytes(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(data));
  try {
    return cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return {};  // OpenCV refused the bytes: imread would report the file unreadable
  }
}

// The decoded image brought to the rig's size, so its content reaches the tracker.
inline cv::Mat at_rig_size(const cv::Mat& img) {
  const cv::Size size(fuzz_rig().image_width, fuzz_rig().image_height);
  if (img.size() == size) return img;
  cv::Mat out;
  cv::resize(img, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

}  // namespace beatsim::fuzz
