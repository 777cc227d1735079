// Rig YAML (vision/rig.hpp, an OpenCV FileStorage file), then the rectification built from it,
// as `beatsim track` does.
#include <opencv2/core.hpp>

#include "tests/fuzz/fuzz_support.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"

namespace beatsim::fuzz {

void rig_yaml(const std::uint8_t* data, std::size_t size) {
  const auto file = write_input(as_text(data, size), "rig.yaml");
  vision::StereoRig rig;
  try {
    rig = vision::read_rig(file);
  } catch (const std::invalid_argument&) {
    return;
  }
  require(rig.image_width > 0 && rig.image_height > 0, "accepted rig has no image size");
  require_finite(rig.left.K, "accepted K1");
  require_finite(rig.T, "accepted T");
  // Rectification maps cost width x height floats: only for sizes a camera has.
  if (static_cast<long>(rig.image_width) * rig.image_height > 4096L * 4096L) return;
  try {
    const vision::RectifyGeometry g = vision::stereo_rectify(rig);
    (void)g;
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace beatsim::fuzz
