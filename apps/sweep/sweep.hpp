// apps/sweep/sweep.hpp
// Parameter sweeps: a YAML sweep file lists, for each key, the values to try
//   material.E: [5, 27.2]
//   geometry.thickness: [1.6, 2.4]
//   fem.formulation: [linear, nonlinear]
//   reference: [calculix]
// (keys are `--set` scene paths or command options; the caller says which are valid). The
// configurations are the cartesian product in file order, the last key varying fastest. run()
// splits them over MPI ranks (mpirun -np N), calls the job once per configuration and gathers the
// outputs on rank 0 in configuration order, so what rank 0 writes is byte for byte what a serial
// run writes. Without mpirun (or built without MPI) it runs serially in the one process.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace beatsim::sweep {

// A bad sweep file; what() names the file and the key (the command exits 2 on it).
struct SweepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Axis {
  std::string key;
  std::vector<std::string> values;  // as written in the file (so "27.20" stays "27.20")
};
struct Sweep {
  std::string source;      // file name, for messages
  std::vector<Axis> axes;  // file order
};

// valid_keys: the keys the command accepts. Throws SweepError for a file that cannot be read, is
// not a map, has a key not in valid_keys, a value that is not a non-empty list of scalars, or a key
// twice.
Sweep load_sweep(const std::filesystem::path& file, const std::vector<std::string>& valid_keys);
Sweep parse_sweep(const std::string& yaml, const std::string& source,
                  const std::vector<std::string>& valid_keys);

// One configuration: (key, value) in axis order.
using Configuration = std::vector<std::pair<std::string, std::string>>;
std::vector<Configuration> expand(const Sweep& sweep);
// "material.E=5 geometry.thickness=1.6": for logs and error messages.
std::string describe(const Configuration& c);
// The value of `key` in c, or `fallback` when the sweep does not vary it.
std::string value_of(const Configuration& c, const std::string& key, const std::string& fallback = {});

// What one configuration produced: a row of text and files (name relative to the output
// directory, bytes).
struct Output {
  std::string row;
  std::vector<std::pair<std::string, std::string>> files;
};
using Job = std::function<Output(std::size_t index, const Configuration& configuration)>;

enum class Split { round_robin, blocks };

// MPI for the lifetime of the object: initialised when the process was started by mpirun (Open MPI
// or a PMI launcher sets the rank in the environment) and the build has MPI; otherwise one serial
// rank. Construct one per process, before any run().
class Context {
 public:
  Context(int& argc, char**& argv);
  Context();  // for a subcommand that has no argc/argv at hand (MPI_Init(nullptr, nullptr))
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return mpi_; }

 private:
  void init(int* argc, char*** argv);
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

// The configuration indices rank `rank` of `size` runs.
std::vector<std::size_t> assignment(std::size_t n, int rank, int size, Split split);

// Runs every configuration once over the ranks of ctx. On rank 0: the outputs in configuration
// order; on the other ranks: empty. A job that throws on any rank makes rank 0 throw SweepError
// naming the configuration (every rank still returns: no rank waits forever).
std::vector<Output> run(const Context& ctx, const std::vector<Configuration>& configurations, const Job& job,
                        Split split = Split::round_robin);

// Writes every output's files under dir (names must be relative and stay inside dir; a name twice
// is an error). Call on rank 0.
void write_files(const std::filesystem::path& dir, const std::vector<Output>& outputs);

}  // namespace beatsim::sweep
