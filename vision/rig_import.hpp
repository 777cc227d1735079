// vision/rig_import.hpp
// Rig files from the common OpenCV stereo-calibration layout (M1, D1, M2, D2, R, T; e.g. OpenCV's
// stereo_calib sample, SurgT calibration.yaml) into beatsim's rig contract (vision/rig.hpp).
#pragma once

#include <filesystem>

#include "vision/rig.hpp"

namespace beatsim::vision {

// Extra keys in the file are ignored (they are not part of the foreign layout's contract); the
// image size is not in that layout and must be given. D1, D2: any OpenCV model (4, 5, 8, 12 or 14
// coefficients, 1xN or Nx1). World frame = left camera. Throws RigError.
StereoRig import_m1d1_rig(const std::filesystem::path& file, int image_width, int image_height);

}  // namespace beatsim::vision
