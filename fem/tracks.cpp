#include "fem/tracks.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

namespace beatsim::fem {

TrackTable read_tracks(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot open the tracks file");
  std::string line;
  auto fail = [&](int ln, const std::string& what) {
    throw std::invalid_argument(file.string() + ":" + std::to_string(ln) + ": " + what);
  };
  if (!std::getline(in, line)) fail(1, "empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "frame,node,x,y,z,valid")
    fail(1, "expected the header frame,node,x,y,z,valid, got '" + line + "'");
  TrackTable t;
  std::map<int, int> slot;
  int ln = 1;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string field[6];
    for (auto& f : field)
      if (!std::getline(ss, f, ',')) fail(ln, "expected 6 fields");
    double v[6];
    for (int k = 0; k < 6; ++k) {
      std::size_t used = 0;
      try {
        v[k] = std::stod(field[k], &used);
      } catch (const std::exception&) {
        used = std::string::npos;
      }
      if (used != field[k].size()) {
        if (k >= 2 && k <= 4 && (field[k] == "nan" || field[k] == "NaN" || field[k].empty()))
          v[k] = std::numeric_limits<double>::quiet_NaN();
        else
          fail(ln, "field " + std::to_string(k + 1) + " '" + field[k] + "' is not a number");
      }
    }
    // Range before the cast: converting a double outside int's range is undefined behaviour.
    const auto index = [](double x) {
      return x >= 0 && x <= std::numeric_limits<int>::max() && x == std::floor(x);
    };
    if (!index(v[0])) fail(ln, "frame must be a non-negative integer");
    if (!index(v[1])) fail(ln, "node must be a non-negative integer");
    const int frame = static_cast<int>(v[0]), node = static_cast<int>(v[1]);
    if (frame == t.frame_count()) {  // a new frame
      const auto n = static_cast<Eigen::Index>(t.nodes.size());
      t.positions.push_back(
          Eigen::MatrixX3d::Constant(frame == 0 ? 0 : n, 3, std::numeric_limits<double>::quiet_NaN()));
      t.valid.emplace_back(static_cast<std::size_t>(n), 0);
    } else if (frame != t.frame_count() - 1) {
      fail(ln, "frame " + std::to_string(frame) + " out of order");
    }
    auto it = slot.find(node);
    if (frame == 0) {
      if (it != slot.end()) fail(ln, "node " + std::to_string(node) + " repeated in frame 0");
      it = slot.emplace(node, static_cast<int>(t.nodes.size())).first;
      t.nodes.push_back(node);
      auto& P = t.positions[0];
      P.conservativeResize(P.rows() + 1, 3);
      t.valid[0].push_back(0);
    } else if (it == slot.end()) {
      fail(ln, "node " + std::to_string(node) + " is not in frame 0");
    }
    const int k = it->second;
    t.positions.back().row(k) << v[2], v[3], v[4];
    // A non-finite position claimed valid is kept as such: the solver flags the frame.
    t.valid.back()[static_cast<std::size_t>(k)] = v[5] != 0;
  }
  if (t.nodes.empty()) fail(ln, "no tracked nodes");
  return t;
}

Eigen::MatrixX3d track_displacements(const TrackTable& t, int frame, const Eigen::MatrixX3d& rest,
                                     std::vector<std::uint8_t>& valid) {
  const auto n = static_cast<Eigen::Index>(t.nodes.size());
  Eigen::MatrixX3d d(n, 3);
  valid.assign(static_cast<std::size_t>(n), 0);
  for (Eigen::Index k = 0; k < n; ++k) {
    const bool v0 = t.valid[0][static_cast<std::size_t>(k)] && t.positions[0].row(k).allFinite();
    const Eigen::RowVector3d r =
        v0 ? Eigen::RowVector3d(t.positions[0].row(k)) : Eigen::RowVector3d(rest.row(k));
    const bool vf = t.valid[static_cast<std::size_t>(frame)][static_cast<std::size_t>(k)];
    valid[static_cast<std::size_t>(k)] = vf;
    // Invalid: zero (ignored downstream); valid but non-finite stays non-finite, to be flagged.
    d.row(k) = vf ? Eigen::RowVector3d(t.positions[static_cast<std::size_t>(frame)].row(k) - r)
                  : Eigen::RowVector3d::Zero();
  }
  return d;
}

}  // namespace beatsim::fem
