// vision/blob.hpp
// Blob analysis for fiducial dots (paper 3.3): an Otsu threshold computed inside the search window
// (so a global or slowly varying lighting change moves the threshold with it), connected
// components, area and shape filters, and an intensity-weighted sub-pixel centroid
// c = sum w_i x_i / sum w_i with w_i = |I_i - b| over the component grown by 2 px, b the local
// background (median of the surround of that component, not of the whole window, so a lighting
// gradient, a dark clamping ring or a neighbour in the window does not bias it).
// Each blob also says whether it looks whole: a dot half hidden by an instrument is cut by the
// occluder, so its shape is no longer centrally symmetric and its surround is not uniform.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

namespace beatsim::vision {

// Dots brighter or darker than their surround; `automatic`: decided from the images by
// choose_polarity (detect_blobs itself needs bright or dark).
enum class Polarity { bright, dark, automatic };

const char* polarity_name(Polarity p);

struct BlobParams {
  Polarity polarity = Polarity::bright;
  double min_area = 6;       // px^2
  double max_area = 4000;    // px^2
  double min_fill = 0.55;    // area / bounding-box area; a disc gives pi/4 = 0.785
  double max_aspect = 2.5;   // bounding-box long side / short side
  double min_contrast = 20;  // grey levels between the window's darkest and brightest pixel
  bool keep_cut = false;     // also return components cut by the window border (Blob::cut set)
};

struct Blob {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // px, in full-image coordinates
  double area = 0;                                   // px^2
  cv::Rect box;
  double contrast = 0;  // grey levels between the local background and the blob's extreme pixel
  // Share of the blob's pixels whose point reflection through the blob's centroid is also in the
  // blob: 1 for a whole disc or ellipse (any size, any perspective), about 0.8 for a half disc.
  double symmetry = 1;
  // Share of the surround (the ring just outside the blob) that differs from the local background
  // by more than half the blob's contrast: 0 on clean rubber; an occluder edge raises it.
  double clutter = 0;
  bool cut = false;  // touches the window border (returned only with BlobParams::keep_cut)
};

// Scratch images reused between calls, so tracking a fixed-size window allocates nothing.
struct BlobWorkspace {
  struct Component {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0, area = 0;  // bounding box (inclusive), px^2
    double sx = 0, sy = 0;                         // sums of x and y
  };
  cv::Mat labels;  // CV_32S, the window's component labels (0: background)
  std::vector<int> parent, index;
  std::vector<Component> components;
  std::vector<unsigned char> surround;
};

// Blobs inside `roi` (clipped to the image) of an 8-bit single-channel image. A component touching
// the window border is cut off and rejected (or flagged, with keep_cut). Appends to `out` (cleared
// first). Throws std::invalid_argument for a non-grey image or an automatic polarity.
void detect_blobs(const cv::Mat& gray, cv::Rect roi, const BlobParams& params, BlobWorkspace& ws,
                  std::vector<Blob>& out);

// The polarity of dots expected near `seeds` (px): under each polarity, the seeds with exactly one
// whole blob within `gate` px (a window of half size `half` px around each seed) are counted; the
// polarity that explains more seeds wins, ties going to the one whose blob areas agree better
// (real dots are alike, distractors are not). `automatic` when neither finds any.
struct PolarityChoice {
  Polarity polarity = Polarity::automatic;
  int bright = 0, dark = 0;  // seeds explained under each polarity
};
PolarityChoice choose_polarity(const cv::Mat& gray, const std::vector<Eigen::Vector2d>& seeds, int half,
                               double gate, BlobParams params, BlobWorkspace& ws);

}  // namespace beatsim::vision
