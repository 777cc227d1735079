// fem/tracks.hpp
// The tracked-node table the vision stage writes (`beatsim track dots`): CSV with the header
// `frame,node,x,y,z,valid` (world mm, node = mesh node id, valid 0/1), one row per node and frame,
// frames 0..F-1 in order, frame 0 the rest shape. Read into per-frame displacement matrices.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace beatsim::fem {

struct TrackTable {
  std::vector<int> nodes;                        // node ids, in the order of frame 0
  std::vector<Eigen::MatrixX3d> positions;       // per frame, #nodes by 3 (mm); NaN when missing
  std::vector<std::vector<std::uint8_t>> valid;  // per frame, one flag per node
  int frame_count() const { return static_cast<int>(positions.size()); }
};

// Throws std::invalid_argument naming the file, the line and the problem: wrong header, a
// non-numeric field, a node not seen in frame 0, frames out of order, an empty table.
TrackTable read_tracks(const std::filesystem::path& file);

// Displacements of frame f relative to frame 0 (the rest shape); a node invalid in either frame
// is marked invalid. rest: #nodes by 3 fallback positions for nodes invalid in frame 0.
Eigen::MatrixX3d track_displacements(const TrackTable& t, int frame, const Eigen::MatrixX3d& rest,
                                     std::vector<std::uint8_t>& valid);

}  // namespace beatsim::fem
