// apps/reference/calculix.cpp
#include "apps/reference/calculix.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace beatsim::reference {
namespace fs = std::filesystem;
namespace {

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string tail(const std::string& text, int lines) {
  std::size_t at = text.size();
  for (int n = 0; n <= lines && at > 0; ++n) {
    const auto nl = text.rfind('\n', at - 1);
    if (nl == std::string::npos) return text;
    at = nl;
  }
  return text.substr(at);
}

std::string ccx_executable(const RunOptions& o) {
  if (!o.executable.empty()) return o.executable;
  const char* env = std::getenv("BEATSIM_CCX");
  return env && *env ? env : "ccx";
}

// Runs `ccx -i deck` in dir with its output in dir/ccx.log; returns the exit status (127: could
// not be started). Reports the increment status every few seconds through progress.
int run_ccx(const fs::path& dir, const RunOptions& o) {
  const std::string exe = ccx_executable(o);
  const pid_t pid = ::fork();
  if (pid < 0) throw CalculixError("cannot start CalculiX: fork failed");
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int fd = ::open("ccx.log", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) ::_exit(126);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::setenv("OMP_NUM_THREADS", std::to_string(o.threads).c_str(), 1);
    ::setenv("CCX_NPROC_EQUATION_SOLVER", std::to_string(o.threads).c_str(), 1);
    char* argv[] = {const_cast<char*>(exe.c_str()), const_cast<char*>("-i"), const_cast<char*>("deck"),
                    nullptr};
    ::execvp(exe.c_str(), argv);
    ::_exit(127);
  }
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last_report > std::chrono::seconds(5)) {
      last_report = now;
      // The .cvg gains a line per Newton iteration: step, increment, attempt, iteration, ...
      std::string cvg = tail(slurp(dir / "deck.cvg"), 1);
      while (!cvg.empty() && (cvg.back() == '\n' || cvg.back() == ' ')) cvg.pop_back();
      cvg.erase(0, cvg.find_first_not_of('\n'));
      const double secs = std::chrono::duration<double>(now - start).count();
      o.progress("  CalculiX running " + std::to_string(static_cast<int>(secs)) +
                 " s; last iteration (step inc attempt iter contact resid% corr%...):" + cvg.substr(0, 60));
    }
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

bool has_time(const std::vector<DatBlock>& blocks, double t) {
  for (const auto& b : blocks)
    if (std::abs(b.time - t) <= 1e-6 * std::max(1.0, std::abs(t))) return true;
  return false;
}

}  // namespace

std::string deck_hash(const std::string& deck) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : deck) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::vector<DatBlock> parse_dat(const std::string& text, const std::string& source) {
  std::vector<DatBlock> blocks;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto for_set = line.find(" for set ");
    const auto and_time = line.find(" and time ");
    if (for_set != std::string::npos && and_time != std::string::npos && and_time > for_set) {
      DatBlock b;
      const std::string head = line.substr(0, line.find('(') < for_set ? line.find('(') : for_set);
      const auto first = head.find_first_not_of(' ');
      const auto last = head.find_last_not_of(' ');
      b.quantity = first == std::string::npos ? "" : head.substr(first, last - first + 1);
      std::istringstream set_in(line.substr(for_set + 9, and_time - for_set - 9));
      set_in >> b.set;
      try {
        b.time = std::stod(line.substr(and_time + 10));
      } catch (const std::exception&) {
        throw CalculixError(source + ":" + std::to_string(line_no) + ": no time in '" + line + "'");
      }
      blocks.push_back(std::move(b));
      continue;
    }
    if (blocks.empty() || line.find_first_not_of(' ') == std::string::npos) continue;
    std::istringstream row(line);
    std::vector<double> v;
    double x;
    while (row >> x) v.push_back(x);
    if (!row.eof()) continue;  // a line of text, not data
    auto& rows = blocks.back().rows;
    if (v.size() == 3) {
      rows.push_back({0, {v[0], v[1], v[2]}});
    } else if (v.size() == 4) {
      rows.push_back({static_cast<int>(v[0]), {v[1], v[2], v[3]}});
    } else {
      throw CalculixError(source + ":" + std::to_string(line_no) + ": expected 3 or 4 numbers in '" + line +
                          "'");
    }
  }
  return blocks;
}

fs::path default_cache_dir() {
  if (const char* env = std::getenv("BEATSIM_REFERENCE_CACHE"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return fs::path(xdg) / "beatsim" / "reference";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "beatsim" / "reference";
  return fs::temp_directory_path() / "beatsim-reference";
}

namespace {

// A complete entry holds the identical deck and a .dat with every output time; anything else
// (another deck under this hash, a damaged entry) is never used.
bool read_cached_entry(CalculixRun& run, const std::string& deck, const std::vector<double>& expected_times) {
  if (!fs::exists(run.dir / "deck.dat") || slurp(run.dir / "deck.inp") != deck) return false;
  run.dat = slurp(run.dir / "deck.dat");
  const auto blocks = parse_dat(run.dat, (run.dir / "deck.dat").string());
  bool complete = true;
  for (double t : expected_times) complete = complete && has_time(blocks, t);
  if (complete) run.cached = true;
  return complete;
}

// A fresh work folder in the cache holding the deck, unique to this process.
fs::path prepare_work_folder(const fs::path& cache, const std::string& hash, const std::string& deck) {
  std::error_code ec;
  fs::create_directories(cache, ec);
  const fs::path tmp = cache / (hash + ".tmp-" + std::to_string(::getpid()) + "-" +
                                std::to_string(std::random_device{}() % 1000000));
  fs::remove_all(tmp, ec);
  if (!fs::create_directories(tmp, ec))
    throw CalculixError(tmp.string() + ": cannot create the CalculiX work folder (" + ec.message() + ")");
  std::ofstream out(tmp / "deck.inp", std::ios::binary);
  out << deck;
  if (!out) throw CalculixError((tmp / "deck.inp").string() + ": cannot write the deck");
  return tmp;
}

// Runs ccx in the work folder and reads its .dat into run; on failure the folder is kept as
// <hash>.failed for inspection and CalculixError thrown.
void solve_in_work_folder(const fs::path& tmp, const fs::path& cache, CalculixRun& run,
                          const std::vector<double>& expected_times, const RunOptions& o) {
  std::error_code ec;
  const fs::path deck_file = run.dir / "deck.inp";
  const int rc = run_ccx(tmp, o);
  const std::string log = slurp(tmp / "ccx.log");
  auto fail = [&](const std::string& why) {
    const std::string kept = (cache / (run.hash + ".failed")).string();
    fs::remove_all(kept, ec);
    fs::rename(tmp, kept, ec);  // kept for inspection, never read as a result
    if (ec) fs::remove_all(tmp, ec);
    throw CalculixError("CalculiX " + why + " on deck " + kept + "/deck.inp (hash " + run.hash +
                        "); last lines of its output:" + tail(log, 12));
  };
  if (rc == 127) {
    fs::remove_all(tmp, ec);
    throw CalculixError("CalculiX executable '" + ccx_executable(o) +
                        "' not found: install the Debian package calculix-ccx (.ci/install-deps) or set "
                        "BEATSIM_CCX; deck " +
                        deck_file.string());
  }
  if (rc != 0) fail("failed (exit " + std::to_string(rc) + ")");
  if (log.find("Job finished") == std::string::npos) fail("stopped before 'Job finished'");
  run.dat = slurp(tmp / "deck.dat");
  const auto blocks = parse_dat(run.dat, (tmp / "deck.dat").string());
  for (double t : expected_times)
    if (!has_time(blocks, t)) fail("did not converge to step time " + std::to_string(t));
}

// Moves the solved work folder to the cache entry of its hash.
void store_result(const fs::path& tmp, const CalculixRun& run) {
  std::error_code ec;
  fs::remove_all(run.dir, ec);
  fs::rename(tmp, run.dir, ec);
  if (ec) {
    fs::remove_all(tmp);
    throw CalculixError(run.dir.string() + ": cannot store the CalculiX result (" + ec.message() + ")");
  }
}

}  // namespace

CalculixRun run_calculix(const std::string& deck, const std::vector<double>& expected_times,
                         const RunOptions& o) {
  const fs::path cache = o.cache_dir.empty() ? default_cache_dir() : o.cache_dir;
  CalculixRun run;
  run.hash = deck_hash(deck);
  run.dir = cache / run.hash;
  if (read_cached_entry(run, deck, expected_times)) return run;
  const fs::path tmp = prepare_work_folder(cache, run.hash, deck);
  if (o.progress)
    o.progress("reference: solving deck " + run.hash + " with " + ccx_executable(o) + " in " + tmp.string());
  const auto start = std::chrono::steady_clock::now();
  solve_in_work_folder(tmp, cache, run, expected_times, o);
  store_result(tmp, run);
  if (o.progress)
    o.progress(
        "reference: deck " + run.hash + " solved in " +
        std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
        " s");
  return run;
}

}  // namespace beatsim::reference
