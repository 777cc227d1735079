// apps/reference/calculix.hpp
// The file contract with CalculiX: a deck in, `ccx` run in a cache folder keyed by a hash of the
// deck text, the .dat read back. A cache entry is only ever a complete run (solved in a temporary
// folder, renamed when complete) whose stored deck is byte-identical to the one asked for.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::reference {

// CalculiX missing, failing or not converging. Derives from std::invalid_argument so that the
// command line reports it as an unusable input (exit 2); what() names the deck and ends with the
// last lines of CalculiX's output.
class CalculixError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// 64-bit FNV-1a of the text, 16 lowercase hex digits.
std::string deck_hash(const std::string& deck);

// One block of a CalculiX .dat file, e.g. "total force (fx,fy,fz) for set TIP and time 0.5":
// quantity "total force", set "TIP", time 0.5, one row with node 0; or "displacements" with one
// row per node (CalculiX's 1-based ids).
struct DatBlock {
  std::string quantity;
  std::string set;
  double time = 0;
  std::vector<std::pair<int, std::array<double, 3>>> rows;
};

// Parses the blocks of a .dat text; `source` names the file in errors. Throws CalculixError on a
// malformed block.
std::vector<DatBlock> parse_dat(const std::string& text, const std::string& source);

struct RunOptions {
  std::filesystem::path cache_dir;                   // empty: default_cache_dir()
  std::string executable;                            // empty: $BEATSIM_CCX, else "ccx" on PATH
  std::function<void(const std::string&)> progress;  // optional, e.g. print to stderr
  int threads = 1;                                   // OMP_NUM_THREADS for ccx (the machine is shared)
};

// $BEATSIM_REFERENCE_CACHE, else $XDG_CACHE_HOME/beatsim/reference, else ~/.cache/beatsim/reference.
std::filesystem::path default_cache_dir();

struct CalculixRun {
  std::string hash;
  std::filesystem::path dir;  // holds deck.inp, deck.dat, ccx.log
  std::string dat;            // text of deck.dat
  bool cached = false;        // reused a complete cache entry
};

// Solves the deck, or reuses a complete cache entry with the identical deck. `expected_times`
// lists the output times the .dat must contain (a run that stopped early did not converge).
CalculixRun run_calculix(const std::string& deck, const std::vector<double>& expected_times,
                         const RunOptions& options = {});

}  // namespace beatsim::reference
