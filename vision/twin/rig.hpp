// vision/twin/rig.hpp
// The digital twin's stereo rig, derived from a physical description (lens, sensor, placement)
// rather than typed-in matrices: `beatsim twin rig` writes assets/rigs/default.yaml from it.
#pragma once

#include "vision/rig.hpp"

namespace beatsim::vision {

struct TwinRigSpec {
  int image_width = 640;
  int image_height = 480;
  double distance = 250.0;  // mm, from the midpoint of the two cameras to the membrane centre
  // mm; both cameras aim at the membrane centre (toe-in verge 2 atan(b / 2d) = 22.6 degrees),
  // depth resolution d^2 / (f b) = 0.59 mm per pixel of disparity. The rectifier must then keep a
  // separate cx per view (vision/rectify.hpp does): with one cx for both views (zero disparity at
  // infinity) the membrane's disparity f b / d = 427 px cannot be split inside 640 px.
  double baseline = 100.0;
  double elevation_deg = 12.0;  // the rig looks down on the membrane from this tilt about world x
  // An 8 mm machine-vision lens on a 1/3" sensor read out at 640 x 480 (7.5 um effective pixels):
  // f = 8 mm / 7.5 um = 1066.7 px, a 33 x 25 degree field of view; the 78 mm disc spans 333 px.
  double lens_focal_mm = 8.0;
  double pixel_pitch_um = 7.5;
  double focal_mismatch = 0.004;     // the right lens is 0.4 % longer (typical focal tolerance)
  double aspect_mismatch = 0.001;    // fy / fx - 1 (non-square pixels / sensor tilt)
  double principal_offset_px = 3.0;  // principal points a few pixels off the image centre
  // Mild barrel distortion of such a lens (a few pixels at the corners); the right lens differs.
  double k1 = -0.08;
  double k2 = 0.05;
  double tangential = 4e-4;  // p1, p2 (lens decentring)
  // The 78 mm disc must lie inside both images with this margin (checked).
  double membrane_radius = 39.0;  // mm
  double margin_px = 25.0;
};

// Builds the rig; R_wl, t_wl place it in the membrane world (rest plane z = 0, centre at origin,
// z towards the cameras). Throws std::invalid_argument naming the field when a value is out of
// range or the disc does not fit both views with the margin.
StereoRig make_twin_rig(const TwinRigSpec& spec);

}  // namespace beatsim::vision
