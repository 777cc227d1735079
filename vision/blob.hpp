// vision/blob.hpp
// Blob analysis for fiducial dots (paper 3.3): an Otsu threshold computed inside the search window
// (so a global or slowly varying lighting change moves the threshold with it), connected
// components, area and shape filters, and an intensity-weighted sub-pixel centroid
// c = sum w_i x_i / sum w_i with w_i = |I_i - threshold| over the component's pixels.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

namespace beatsim::vision {

enum class Polarity { bright, dark };  // dots brighter or darker than their surround

struct BlobParams {
  Polarity polarity = Polarity::bright;
  double min_area = 6;       // px^2
  double max_area = 4000;    // px^2
  double min_fill = 0.55;    // area / bounding-box area; a disc gives pi/4 = 0.785
  double max_aspect = 2.5;   // bounding-box long side / short side
  double min_contrast = 20;  // grey levels between the window's darkest and brightest pixel
};

struct Blob {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // px, in full-image coordinates
  double area = 0;                                   // px^2
  cv::Rect box;
};

// Scratch images reused between calls, so tracking a fixed-size window allocates nothing.
struct BlobWorkspace {
  cv::Mat binary, labels, stats, centroids;
};

// Blobs inside `roi` (clipped to the image) of an 8-bit single-channel image. A component touching
// the window border is cut off and rejected. Appends to `out` (cleared first).
void detect_blobs(const cv::Mat& gray, cv::Rect roi, const BlobParams& params, BlobWorkspace& ws,
                  std::vector<Blob>& out);

}  // namespace beatsim::vision
