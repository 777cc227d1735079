#include "apps/sweep/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#if BEATSIM_WITH_MPI
#include <mpi.h>
#endif

namespace beatsim::sweep {

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Length-prefixed records, so outputs of any bytes travel between ranks in one buffer.
void put(std::string& buf, const std::string& s) {
  const std::uint64_t n = s.size();
  buf.append(reinterpret_cast<const char*>(&n), sizeof n);
  buf += s;
}
std::string get(const std::string& buf, std::size_t& at) {
  std::uint64_t n = 0;
  if (at + sizeof n > buf.size()) throw SweepError("sweep: corrupt result buffer between ranks");
  std::memcpy(&n, buf.data() + at, sizeof n);
  at += sizeof n;
  if (at + n > buf.size()) throw SweepError("sweep: corrupt result buffer between ranks");
  std::string s = buf.substr(at, n);
  at += n;
  return s;
}

// One rank's results: per configuration, index, ok flag, the error or the row and files.
struct Record {
  std::size_t index = 0;
  bool ok = true;
  std::string error;
  Output output;
};

std::string encode(const std::vector<Record>& records) {
  std::string buf;
  for (const Record& r : records) {
    put(buf, std::to_string(r.index));
    put(buf, r.ok ? "1" : "0");
    put(buf, r.error);
    put(buf, r.output.row);
    put(buf, std::to_string(r.output.files.size()));
    for (const auto& [name, bytes] : r.output.files) {
      put(buf, name);
      put(buf, bytes);
    }
  }
  return buf;
}

void decode(const std::string& buf, std::vector<Record>& out) {
  std::size_t at = 0;
  while (at < buf.size()) {
    Record r;
    r.index = std::stoull(get(buf, at));
    r.ok = get(buf, at) == "1";
    r.error = get(buf, at);
    r.output.row = get(buf, at);
    const std::size_t nf = std::stoull(get(buf, at));
    for (std::size_t i = 0; i < nf; ++i) {
      std::string name = get(buf, at);
      r.output.files.emplace_back(std::move(name), get(buf, at));
    }
    out.push_back(std::move(r));
  }
}

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

Sweep parse_sweep(const std::string& yaml, const std::string& source,
                  const std::vector<std::string>& valid_keys) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw SweepError(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap() || root.size() == 0)
    throw SweepError(source + ": a sweep file is a map of key: [values], e.g. 'material.E: [5, 27.2]'");
  Sweep s;
  s.source = source;
  std::set<std::string> seen;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw SweepError(source + ": every key must be a name such as material.E");
    const std::string key = kv.first.Scalar();
    if (std::find(valid_keys.begin(), valid_keys.end(), key) == valid_keys.end())
      throw SweepError(source + ": unknown key '" + key + "' (valid keys: " + join(valid_keys) + ")");
    if (!seen.insert(key).second) throw SweepError(source + ": key '" + key + "' appears twice");
    const YAML::Node& list = kv.second;
    if (!list.IsSequence())
      throw SweepError(source + ": key '" + key + "' must have a list of values, e.g. " + key + ": [a, b]");
    if (list.size() == 0) throw SweepError(source + ": key '" + key + "' has an empty list of values");
    Axis axis{key, {}};
    for (const auto& v : list) {
      if (!v.IsScalar() || v.Scalar().empty())
        throw SweepError(source + ": key '" + key +
                         "': every value must be a plain scalar (a number or a word)");
      axis.values.push_back(v.Scalar());
    }
    s.axes.push_back(std::move(axis));
  }
  return s;
}

Sweep load_sweep(const std::filesystem::path& file, const std::vector<std::string>& valid_keys) {
  std::ifstream in(file);
  if (!in) throw SweepError(file.string() + ": cannot read the sweep file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_sweep(text.str(), file.string(), valid_keys);
}

std::vector<Configuration> expand(const Sweep& sweep) {
  std::vector<Configuration> out(1);
  for (const Axis& axis : sweep.axes) {  // each axis nests inside the previous ones
    std::vector<Configuration> next;
    next.reserve(out.size() * axis.values.size());
    for (const Configuration& c : out)
      for (const std::string& v : axis.values) {
        Configuration n = c;
        n.emplace_back(axis.key, v);
        next.push_back(std::move(n));
      }
    out = std::move(next);
  }
  return out;
}

std::string describe(const Configuration& c) {
  std::string s;
  for (const auto& [k, v] : c) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s;
}

std::string value_of(const Configuration& c, const std::string& key, const std::string& fallback) {
  for (const auto& [k, v] : c)
    if (k == key) return v;
  return fallback;
}

std::vector<std::size_t> assignment(std::size_t n, int rank, int size, Split split) {
  std::vector<std::size_t> mine;
  const auto r = static_cast<std::size_t>(rank), p = static_cast<std::size_t>(size);
  if (split == Split::round_robin) {
    for (std::size_t i = r; i < n; i += p) mine.push_back(i);
  } else {  // contiguous blocks, the first n % p ranks one longer
    const std::size_t base = n / p, extra = n % p;
    const std::size_t begin = r * base + std::min(r, extra);
    const std::size_t end = begin + base + (r < extra ? 1 : 0);
    for (std::size_t i = begin; i < end; ++i) mine.push_back(i);
  }
  return mine;
}

Context::Context() {
  int argc = 0;
  char** argv = nullptr;
  init(&argc, &argv);
}

Context::Context(int& argc, char**& argv) { init(&argc, &argv); }

void Context::init(int* argc, char*** argv) {
#if BEATSIM_WITH_MPI
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised && launched_by_mpirun()) {
    MPI_Init(argc, argv);
    mpi_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#else
  (void)argc;
  (void)argv;
  (void)launched_by_mpirun;
#endif
}

Context::~Context() {
#if BEATSIM_WITH_MPI
  if (mpi_) MPI_Finalize();
#endif
}

namespace {

// This rank's share of the configurations, each failure kept as its message.
std::vector<Record> run_assigned(const Context& ctx, const std::vector<Configuration>& configurations,
                                 const Job& job, Split split) {
  std::vector<Record> mine;
  for (std::size_t i : assignment(configurations.size(), ctx.rank(), ctx.size(), split)) {
    Record r;
    r.index = i;
    try {
      r.output = job(i, configurations[i]);
    } catch (const std::exception& e) {
      r.ok = false;
      r.error = e.what();
    }
    mine.push_back(std::move(r));
  }
  return mine;
}

#if BEATSIM_WITH_MPI
// Every rank's encoded records gathered on rank 0 (parts[r] from rank r; empty elsewhere).
std::vector<std::string> gather_on_rank0(const Context& ctx, const std::string& buf) {
  const auto n = static_cast<long long>(buf.size());
  std::vector<long long> sizes(static_cast<std::size_t>(ctx.size()));
  MPI_Gather(&n, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  // Gatherv counts are ints: send in chunks of at most 1 GiB per round.
  std::vector<std::string> parts(static_cast<std::size_t>(ctx.size()));
  for (std::size_t r = 0; r < parts.size(); ++r) parts[r].resize(static_cast<std::size_t>(sizes[r]));
  long long longest = 0;
  for (long long s : sizes) longest = std::max(longest, s);
  MPI_Bcast(&longest, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  const long long chunk = 1LL << 30;
  for (long long off = 0; off < longest || off == 0; off += chunk) {
    const int mine_n = static_cast<int>(std::clamp(n - off, 0LL, chunk));
    std::vector<int> counts(parts.size()), displs(parts.size());
    std::string recv;
    if (ctx.rank() == 0) {
      int total = 0;
      for (std::size_t r = 0; r < parts.size(); ++r) {
        counts[r] = static_cast<int>(std::clamp(sizes[r] - off, 0LL, chunk));
        displs[r] = total;
        total += counts[r];
      }
      recv.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(buf.data() + std::min<long long>(off, n), mine_n, MPI_CHAR, recv.data(), counts.data(),
                displs.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
    if (ctx.rank() == 0)
      for (std::size_t r = 0; r < parts.size(); ++r)
        std::memcpy(parts[r].data() + off, recv.data() + displs[r], static_cast<std::size_t>(counts[r]));
    if (longest == 0) break;
  }
  return parts;
}
#endif

// The outputs in configuration order; a missing or failed configuration is an error.
std::vector<Output> ordered_outputs(std::vector<Record> all,
                                    const std::vector<Configuration>& configurations) {
  std::sort(all.begin(), all.end(), [](const Record& a, const Record& b) { return a.index < b.index; });
  if (all.size() != configurations.size())
    throw SweepError("sweep: results of some configurations are missing");
  std::vector<Output> out;
  out.reserve(all.size());
  for (Record& r : all) {
    if (!r.ok)
      throw SweepError("sweep: configuration " + std::to_string(r.index + 1) + " (" +
                       describe(configurations[r.index]) + ") failed: " + r.error);
    out.push_back(std::move(r.output));
  }
  return out;
}

}  // namespace

std::vector<Output> run(const Context& ctx, const std::vector<Configuration>& configurations, const Job& job,
                        Split split) {
  std::vector<Record> mine = run_assigned(ctx, configurations, job, split);
  std::vector<Record> all;
#if BEATSIM_WITH_MPI
  if (ctx.distributed()) {
    const std::vector<std::string> parts = gather_on_rank0(ctx, encode(mine));
    if (ctx.rank() != 0) return {};
    for (const std::string& p : parts) decode(p, all);
  } else {
    all = std::move(mine);
  }
#else
  all = std::move(mine);
  (void)encode;
  (void)decode;
#endif
  return ordered_outputs(std::move(all), configurations);
}

void write_files(const std::filesystem::path& dir, const std::vector<Output>& outputs) {
  std::set<std::string> names;
  for (const Output& o : outputs)
    for (const auto& [name, bytes] : o.files) {
      const std::filesystem::path rel(name);
      const bool inside = !rel.empty() && rel.is_relative() &&
                          std::none_of(rel.begin(), rel.end(), [](const auto& part) { return part == ".."; });
      if (!inside)
        throw SweepError("sweep: output file name '" + name + "' must be relative and inside " +
                         dir.string());
      if (!names.insert(rel.lexically_normal().string()).second)
        throw SweepError("sweep: two configurations write the same file '" + name + "'");
      const auto path = dir / rel;
      std::filesystem::create_directories(path.parent_path());
      std::ofstream out(path, std::ios::binary);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      if (!out) throw SweepError(path.string() + ": cannot write");
    }
}

}  // namespace beatsim::sweep
