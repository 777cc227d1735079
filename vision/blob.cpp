// vision/blob.cpp
#include "vision/blob.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vision/detail/match.hpp"

namespace beatsim::vision {
namespace {

// Median and clutter of the surround: the pixels 2..4 px outside the blob's box (past the blurred
// rim, inside the window). Clutter counts those deviating by more than half the blob's contrast.
void surround_level(const cv::Mat& win, const cv::Rect& box, int extreme, std::vector<unsigned char>& buf,
                    double& level, double& clutter) {
  const cv::Rect inner = (box - cv::Point(2, 2) + cv::Size(4, 4));
  const cv::Rect outer = (box - cv::Point(4, 4) + cv::Size(8, 8)) & cv::Rect(0, 0, win.cols, win.rows);
  buf.clear();
  for (int y = outer.y; y < outer.y + outer.height; ++y) {
    const uchar* px = win.ptr<uchar>(y);
    const bool row_in = y >= inner.y && y < inner.y + inner.height;
    for (int x = outer.x; x < outer.x + outer.width; ++x) {
      if (row_in && x >= inner.x && x < inner.x + inner.width) {
        x = inner.x + inner.width - 1;
        continue;
      }
      buf.push_back(px[x]);
    }
  }
  if (buf.size() < 8) {  // no room around the blob: the window's edge pixels stand in
    level = -1;
    clutter = 0;
    return;
  }
  auto mid = buf.begin() + static_cast<std::ptrdiff_t>(buf.size() / 2);
  std::nth_element(buf.begin(), mid, buf.end());
  level = *mid;
  const double half_contrast = 0.5 * std::abs(level - extreme);
  int off = 0;
  for (unsigned char v : buf) off += std::abs(v - level) > half_contrast;
  clutter = static_cast<double>(off) / static_cast<double>(buf.size());
}

// Otsu's threshold from a 256-bin histogram of n pixels (as cv::threshold's THRESH_OTSU): the
// level t maximising the between-class variance of {<= t} and {> t}.
int otsu(const int* hist, int n) {
  double mu = 0;
  for (int i = 0; i < 256; ++i) mu += i * static_cast<double>(hist[i]);
  mu /= n;
  double q1 = 0, mu1 = 0, best = 0;
  int t = 0;
  for (int i = 0; i < 256; ++i) {
    const double p = static_cast<double>(hist[i]) / n;
    mu1 *= q1;
    q1 += p;
    const double q2 = 1 - q1;
    if (std::min(q1, q2) < 1e-7 || std::max(q1, q2) > 1 - 1e-7) continue;
    mu1 = (mu1 + i * p) / q1;
    const double mu2 = (mu - q1 * mu1) / q2;
    const double sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
    if (sigma > best) best = sigma, t = i;
  }
  return t;
}

int find(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

// 8-connected components of the pixels on the dot side of t (bright: > t, dark: <= t), two-pass
// union-find; labels 1..n in ws.labels (0: background) and their statistics in ws.components.
int label(const cv::Mat& win, bool bright, int t, BlobWorkspace& ws) {
  ws.labels.create(win.size(), CV_32S);
  std::vector<int>& parent = ws.parent;
  parent.assign(1, 0);
  for (int y = 0; y < win.rows; ++y) {
    const uchar* px = win.ptr<uchar>(y);
    int* lab = ws.labels.ptr<int>(y);
    const int* up = y > 0 ? ws.labels.ptr<int>(y - 1) : nullptr;
    for (int x = 0; x < win.cols; ++x) {
      if (bright ? px[x] <= t : px[x] > t) {
        lab[x] = 0;
        continue;
      }
      int l = 0;
      const int nb[4] = {x > 0 ? lab[x - 1] : 0, (up && x > 0) ? up[x - 1] : 0, up ? up[x] : 0,
                         (up && x + 1 < win.cols) ? up[x + 1] : 0};
      for (int v : nb) {
        if (v == 0) continue;
        if (l == 0) {
          l = find(parent, v);
        } else {
          const int r = find(parent, v);
          if (r != l) parent[static_cast<std::size_t>(std::max(r, l))] = std::min(r, l), l = std::min(r, l);
        }
      }
      if (l == 0) {
        l = static_cast<int>(parent.size());
        parent.push_back(l);
      }
      lab[x] = l;
    }
  }
  // Compact the roots to 1..n.
  std::vector<int>& index = ws.index;
  index.assign(parent.size(), 0);
  int n = 0;
  for (std::size_t i = 1; i < parent.size(); ++i) {
    // A set's root is its smallest label (unions attach the larger root), so it is indexed first.
    const int r = find(parent, static_cast<int>(i));
    index[i] = r == static_cast<int>(i) ? ++n : index[static_cast<std::size_t>(r)];
  }
  ws.components.assign(static_cast<std::size_t>(n) + 1, BlobWorkspace::Component{});
  for (auto& c : ws.components) c.x0 = c.y0 = 1 << 30, c.x1 = c.y1 = -1;
  for (int y = 0; y < win.rows; ++y) {
    int* lab = ws.labels.ptr<int>(y);
    for (int x = 0; x < win.cols; ++x) {
      if (lab[x] == 0) continue;
      const int k = index[static_cast<std::size_t>(lab[x])];
      lab[x] = k;
      BlobWorkspace::Component& c = ws.components[static_cast<std::size_t>(k)];
      c.x0 = std::min(c.x0, x), c.x1 = std::max(c.x1, x), c.y0 = std::min(c.y0, y), c.y1 = std::max(c.y1, y);
      ++c.area;
      c.sx += x;
      c.sy += y;
    }
  }
  return n;
}

}  // namespace

const char* polarity_name(Polarity p) {
  switch (p) {
    case Polarity::bright:
      return "bright";
    case Polarity::dark:
      return "dark";
    case Polarity::automatic:
      break;
  }
  return "auto";
}

void detect_blobs(const cv::Mat& gray, cv::Rect roi, const BlobParams& params, BlobWorkspace& ws,
                  std::vector<Blob>& out) {
  out.clear();
  if (gray.type() != CV_8UC1) throw std::invalid_argument("detect_blobs: the image must be 8-bit grey");
  if (params.polarity == Polarity::automatic)
    throw std::invalid_argument("detect_blobs: the polarity must be bright or dark (see choose_polarity)");
  roi &= cv::Rect(0, 0, gray.cols, gray.rows);
  if (roi.width < 3 || roi.height < 3) return;
  const cv::Mat win = gray(roi);
  const bool bright = params.polarity == Polarity::bright;
  int hist[256] = {};
  for (int y = 0; y < win.rows; ++y) {
    const uchar* px = win.ptr<uchar>(y);
    for (int x = 0; x < win.cols; ++x) ++hist[px[x]];
  }
  int lo = 0, hi = 255;
  while (hist[lo] == 0) ++lo;
  while (hist[hi] == 0) --hi;
  if (hi - lo < params.min_contrast) return;
  const int t = otsu(hist, win.rows * win.cols);
  const int n = label(win, bright, t, ws);
  const cv::Rect whole(0, 0, roi.width, roi.height);
  for (int k = 1; k <= n; ++k) {
    const BlobWorkspace::Component& s = ws.components[static_cast<std::size_t>(k)];
    const cv::Rect box(s.x0, s.y0, s.x1 - s.x0 + 1, s.y1 - s.y0 + 1);
    const double area = s.area;
    if (area < params.min_area || area > params.max_area) continue;
    const bool cut =
        box.x == 0 || box.y == 0 || box.x + box.width == roi.width || box.y + box.height == roi.height;
    if (cut && !params.keep_cut) continue;
    if (!cut) {
      if (area / box.area() < params.min_fill) continue;
      const double aspect =
          static_cast<double>(std::max(box.width, box.height)) / std::min(box.width, box.height);
      if (aspect > params.max_aspect) continue;
    }
    // The blob's extreme grey level, and the point reflection of its pixels through its centroid.
    const double c[2] = {s.sx / s.area, s.sy / s.area};
    int extreme = bright ? 0 : 255, mirrored = 0;
    for (int y = box.y; y < box.y + box.height; ++y) {
      const int* lab = ws.labels.ptr<int>(y);
      const uchar* px = win.ptr<uchar>(y);
      const int my = static_cast<int>(std::lround(2 * c[1] - y));
      const int* mlab = (my >= 0 && my < roi.height) ? ws.labels.ptr<int>(my) : nullptr;
      for (int x = box.x; x < box.x + box.width; ++x) {
        if (lab[x] != k) continue;
        extreme = bright ? std::max<int>(extreme, px[x]) : std::min<int>(extreme, px[x]);
        const int mx = static_cast<int>(std::lround(2 * c[0] - x));
        mirrored += mlab && mx >= 0 && mx < roi.width && mlab[mx] == k;
      }
    }
    double background = 0, clutter = 0;
    surround_level(win, box, extreme, ws.surround, background, clutter);
    if (background < 0)
      background = t;  // (grey level)  // a blob filling its window: the threshold stands in
    // Intensity-weighted centroid: weights I - background over the component grown by 2 px, so the
    // blurred rim is counted symmetrically instead of being cut at the threshold (less noise and
    // less bias than thresholded weights); pixels of other components are left out.
    // A blur skirt falls off monotonically away from the blob: a background pixel weighs no more
    // than its neighbour one step towards the centroid, so the rising edge of something close by
    // (the clamping ring beside a rim dot) is not counted.
    double sw = 0, sx = 0, sy = 0;
    const cv::Rect grown = (box - cv::Point(2, 2) + cv::Size(4, 4)) & whole;
    const auto weight = [&](int x, int y) {
      const int v = win.ptr<uchar>(y)[x];
      return bright ? v - background : background - v;
    };
    const auto step = [](double d) { return d > 0.5 ? 1 : (d < -0.5 ? -1 : 0); };
    for (int y = grown.y; y < grown.y + grown.height; ++y) {
      const int* lab = ws.labels.ptr<int>(y);
      for (int x = grown.x; x < grown.x + grown.width; ++x) {
        if (lab[x] != k && lab[x] != 0) continue;
        double w = weight(x, y);
        if (w <= 0) continue;
        if (lab[x] == 0) w = std::min(w, weight(x - step(x - c[0]), y - step(y - c[1])));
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
    b.contrast = std::abs(background - extreme);
    b.symmetry = mirrored / area;
    b.clutter = clutter;
    b.cut = cut;
    out.push_back(b);
  }
}

PolarityChoice choose_polarity(const cv::Mat& gray, const std::vector<Eigen::Vector2d>& seeds, int half,
                               double gate, BlobParams params, BlobWorkspace& ws) {
  PolarityChoice choice;
  params.keep_cut = false;
  std::vector<Blob> blobs;
  double spread[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    params.polarity = p == 0 ? Polarity::bright : Polarity::dark;
    std::vector<double> areas;
    for (const Eigen::Vector2d& s : seeds) {
      const cv::Rect win(static_cast<int>(std::lround(s.x())) - half,
                         static_cast<int>(std::lround(s.y())) - half, 2 * half + 1, 2 * half + 1);
      detect_blobs(gray, win, params, ws, blobs);
      const detail::Match m =
          detail::nearest_in_gate(blobs, gate, [&](const Blob& b) { return (b.centre - s).norm(); });
      if (m.unambiguous(1.5)) areas.push_back(blobs[static_cast<std::size_t>(m.best)].area);
    }
    (p == 0 ? choice.bright : choice.dark) = static_cast<int>(areas.size());
    if (areas.empty()) continue;
    // Relative spread of the areas: median absolute deviation over the median.
    auto mid = areas.begin() + static_cast<std::ptrdiff_t>(areas.size() / 2);
    std::nth_element(areas.begin(), mid, areas.end());
    const double med = *mid;
    for (double& a : areas) a = std::abs(a - med);
    std::nth_element(areas.begin(), mid, areas.end());
    spread[p] = *mid / med;
  }
  if (choice.bright == 0 && choice.dark == 0) return choice;
  if (choice.bright != choice.dark)
    choice.polarity = choice.bright > choice.dark ? Polarity::bright : Polarity::dark;
  else
    choice.polarity = spread[0] <= spread[1] ? Polarity::bright : Polarity::dark;
  return choice;
}

}  // namespace beatsim::vision
