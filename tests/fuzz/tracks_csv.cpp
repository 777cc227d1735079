// Tracks CSV (fem/tracks.hpp, what `beatsim estimate` reads), then every frame's displacements.
#include <Eigen/Core>

#include "fem/tracks.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace beatsim::fuzz {

void tracks_csv(const std::uint8_t* data, std::size_t size) {
  const auto file = write_input(as_text(data, size), "tracks.csv");
  fem::TrackTable t;
  try {
    t = fem::read_tracks(file);
  } catch (const std::invalid_argument&) {
    return;
  }
  const auto n = static_cast<Eigen::Index>(t.nodes.size());
  require(t.frame_count() > 0 && n > 0, "accepted an empty track table");
  require(t.valid.size() == t.positions.size(), "valid flags and positions disagree in frames");
  const Eigen::MatrixX3d rest = Eigen::MatrixX3d::Zero(n, 3);
  std::vector<std::uint8_t> valid;
  for (int f = 0; f < t.frame_count(); ++f) {
    require(t.positions[static_cast<std::size_t>(f)].rows() == n,
            "frame " + std::to_string(f) + " has the wrong node count");
    require(t.valid[static_cast<std::size_t>(f)].size() == t.nodes.size(),
            "frame " + std::to_string(f) + " has the wrong flag count");
    // A valid but non-finite position stays non-finite by contract (the solver flags the frame);
    // an invalid one must come out as zero.
    const Eigen::MatrixX3d d = fem::track_displacements(t, f, rest, valid);
    require(d.rows() == n && valid.size() == t.nodes.size(), "displacements of the wrong shape");
    for (Eigen::Index i = 0; i < n; ++i)
      if (!valid[static_cast<std::size_t>(i)]) require(d.row(i).isZero(0), "an invalid node moved");
  }
}

}  // namespace beatsim::fuzz
