// vision/blob.cpp
#include "vision/blob.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace beatsim::vision {

void detect_blobs(const cv::Mat& gray, cv::Rect roi, const BlobParams& params, BlobWorkspace& ws,
                  std::vector<Blob>& out) {
  out.clear();
  if (gray.type() != CV_8UC1) throw std::invalid_argument("detect_blobs: the image must be 8-bit grey");
  roi &= cv::Rect(0, 0, gray.cols, gray.rows);
  if (roi.width < 3 || roi.height < 3) return;
  const cv::Mat win = gray(roi);
  double lo = 0, hi = 0;
  cv::minMaxLoc(win, &lo, &hi);
  if (hi - lo < params.min_contrast) return;
  const bool bright = params.polarity == Polarity::bright;
  cv::threshold(win, ws.binary, 0, 255,
                (bright ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV) | cv::THRESH_OTSU);
  // Background level: the mean of the pixels on the background side of the Otsu threshold.
  double bg_sum = 0;
  int bg_n = 0;
  for (int y = 0; y < win.rows; ++y) {
    const uchar* px = win.ptr<uchar>(y);
    const uchar* bin = ws.binary.ptr<uchar>(y);
    for (int x = 0; x < win.cols; ++x)
      if (!bin[x]) bg_sum += px[x], ++bg_n;
  }
  if (bg_n == 0) return;
  const double background = bg_sum / bg_n;
  const int n = cv::connectedComponentsWithStats(ws.binary, ws.labels, ws.stats, ws.centroids, 8, CV_32S);
  for (int k = 1; k < n; ++k) {
    const int* s = ws.stats.ptr<int>(k);
    const cv::Rect box(s[cv::CC_STAT_LEFT], s[cv::CC_STAT_TOP], s[cv::CC_STAT_WIDTH], s[cv::CC_STAT_HEIGHT]);
    const double area = s[cv::CC_STAT_AREA];
    if (area < params.min_area || area > params.max_area) continue;
    if (box.x == 0 || box.y == 0 || box.x + box.width == roi.width || box.y + box.height == roi.height)
      continue;
    if (area / box.area() < params.min_fill) continue;
    const double aspect =
        static_cast<double>(std::max(box.width, box.height)) / std::min(box.width, box.height);
    if (aspect > params.max_aspect) continue;
    // Intensity-weighted centroid: weights I - background over the component grown by 2 px, so the
    // blurred rim is counted symmetrically instead of being cut at the threshold (less noise and
    // less bias than thresholded weights); pixels of other components are left out.
    double sw = 0, sx = 0, sy = 0;
    const cv::Rect grown = (box - cv::Point(2, 2) + cv::Size(4, 4)) & cv::Rect(0, 0, roi.width, roi.height);
    for (int y = grown.y; y < grown.y + grown.height; ++y) {
      const int* lab = ws.labels.ptr<int>(y);
      const uchar* px = win.ptr<uchar>(y);
      for (int x = grown.x; x < grown.x + grown.width; ++x) {
        if (lab[x] != k && lab[x] != 0) continue;
        const double w = bright ? px[x] - background : background - px[x];
        if (w <= 0) continue;
        sw += w;
        sx += w * x;
        sy += w * y;
      }
    }
    if (!(sw > 0)) continue;
    Blob b;
    b.centre = Eigen::Vector2d(roi.x + sx / sw, roi.y + sy / sw);
    b.area = area;
    b.box = box + roi.tl();
    out.push_back(b);
  }
}

}  // namespace beatsim::vision
