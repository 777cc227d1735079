// vision/detail/match.hpp
// The gated nearest-blob search of both dot trackers (from frame to frame in point_tracker, along
// the scanline in dot_tracker): the nearest candidate inside the gate and the runner-up's distance,
// so that a match with a runner-up nearly as close (two dots in the gate) can be refused.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "vision/blob.hpp"

namespace beatsim::vision::detail {

struct Match {
  int best = -1;  // index among the candidates, -1 when none is inside the gate
  double d_best = std::numeric_limits<double>::infinity();
  double d_second = std::numeric_limits<double>::infinity();

  // The runner-up must be farther than ratio times the best plus one pixel.
  bool unambiguous(double ratio) const { return best >= 0 && d_second >= ratio * d_best + 1.0; }
};

// Areas within a factor max_ratio of each other (a dot does not halve or double between frames or
// between the two views).
inline bool similar_area(double a, double b, double max_ratio) {
  return a <= max_ratio * b && a * max_ratio >= b;
}

// distance(blob) -> px, or a negative value to skip the candidate.
template <class Distance>
Match nearest_in_gate(const std::vector<Blob>& candidates, double gate, Distance distance) {
  Match m;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const double d = distance(candidates[c]);
    if (d < 0 || d > gate) continue;
    if (d < m.d_best) {
      m.d_second = m.d_best;
      m.d_best = d;
      m.best = static_cast<int>(c);
    } else if (d < m.d_second) {
      m.d_second = d;
    }
  }
  return m;
}

}  // namespace beatsim::vision::detail
