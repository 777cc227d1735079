// sweep_demo SWEEP.yaml OUTDIR [--split blocks]: a tiny deterministic study per configuration
// (the centre deflection of a clamped square plate under a uniform load, by Jacobi iteration of
// the plate equation split into two Poisson problems), for testing the sweep library under mpirun
// against a serial run. Writes OUTDIR/results.csv and one OUTDIR/cases/NNN.txt per configuration;
// prints the wall time of the sweep on rank 0. Exit 2 on a bad sweep file.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include "apps/sweep/sweep.hpp"

namespace {

using beatsim::sweep::Configuration;
using beatsim::sweep::value_of;

// Clamped-ish plate via the biharmonic split D lap(lap w) = q: lap m = -q, lap w = -m / D, on an
// n x n grid of side 78 mm with zero boundary values (simply supported: Navier's classic problem,
// Timoshenko & Woinowsky-Krieger ch. 5), Jacobi sweeps until the update is below 1e-12.
std::vector<double> solve(double e_mpa, double t_mm, int n, double q) {
  const double nu = 0.45, h = 78.0 / (n + 1);
  const double d = e_mpa * t_mm * t_mm * t_mm / (12 * (1 - nu * nu));
  auto poisson = [&](const std::vector<double>& rhs) {
    std::vector<double> u(static_cast<std::size_t>(n * n), 0.0), next = u;
    auto at = [&](const std::vector<double>& v, int i, int j) {
      return i < 0 || j < 0 || i >= n || j >= n ? 0.0 : v[static_cast<std::size_t>(i * n + j)];
    };
    for (int it = 0; it < 200000; ++it) {
      double change = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto k = static_cast<std::size_t>(i * n + j);
          next[k] =
              0.25 * (at(u, i - 1, j) + at(u, i + 1, j) + at(u, i, j - 1) + at(u, i, j + 1) + h * h * rhs[k]);
          change = std::max(change, std::abs(next[k] - u[k]));
        }
      u.swap(next);
      if (change < 1e-12) break;
    }
    return u;
  };
  const std::vector<double> m = poisson(std::vector<double>(static_cast<std::size_t>(n * n), q));
  std::vector<double> rhs(m.size());
  for (std::size_t k = 0; k < m.size(); ++k) rhs[k] = m[k] / d;
  return poisson(rhs);
}

double study_cpu_s = 0;  // CPU time this rank spent in study()

beatsim::sweep::Output study(std::size_t index, const Configuration& c) {
  const std::clock_t c0 = std::clock();
  const double e = std::stod(value_of(c, "material.E", "27.2"));
  const double t = std::stod(value_of(c, "geometry.thickness", "1.6"));
  const int n = std::stoi(value_of(c, "mesh.n", "24"));
  const std::string formulation = value_of(c, "fem.formulation", "linear");
  const double q = formulation == "nonlinear" ? 0.5e-3 : 1e-3;  // MPa
  const std::vector<double> w = solve(e, t, n, q);
  const double centre = w[static_cast<std::size_t>((n / 2) * n + n / 2)];
  char row[256];
  std::snprintf(row, sizeof row, "%zu,%s,%s,%d,%s,%.12g", index, value_of(c, "material.E", "27.2").c_str(),
                value_of(c, "geometry.thickness", "1.6").c_str(), n, formulation.c_str(), centre);
  std::string file;
  for (std::size_t k = 0; k < w.size(); k += 7) {
    char v[40];
    std::snprintf(v, sizeof v, "%.12g\n", w[k]);
    file += v;
  }
  char name[64];
  std::snprintf(name, sizeof name, "cases/%03zu.txt", index);
  study_cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return {row, {{name, file}}};
}

}  // namespace

int main(int argc, char** argv) {
  beatsim::sweep::Context mpi(argc, argv);
  if (argc < 3) {
    if (mpi.rank() == 0) std::cerr << "usage: sweep_demo SWEEP.yaml OUTDIR [--split blocks]\n";
    return 2;
  }
  const auto split = argc > 4 && std::string(argv[3]) == "--split" && std::string(argv[4]) == "blocks"
                         ? beatsim::sweep::Split::blocks
                         : beatsim::sweep::Split::round_robin;
  try {
    const auto sweep = beatsim::sweep::load_sweep(
        argv[1], {"material.E", "geometry.thickness", "mesh.n", "fem.formulation"});
    const auto configurations = beatsim::sweep::expand(sweep);
    const auto t0 = std::chrono::steady_clock::now();
    const auto outputs = beatsim::sweep::run(mpi, configurations, study, split);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // CPU time of this rank: on a loaded machine the wall clock says little about the split.
    std::printf("sweep_demo rank %d/%d: cpu %.3f s\n", mpi.rank(), mpi.size(), study_cpu_s);
    std::fflush(stdout);
    if (mpi.rank() != 0) return 0;
    std::filesystem::create_directories(argv[2]);
    beatsim::sweep::write_files(argv[2], outputs);
    std::string csv = "index,E_MPa,thickness_mm,n,formulation,centre_deflection_mm\n";
    for (const auto& o : outputs) csv += o.row + "\n";
    beatsim::sweep::write_files(argv[2], {{"", {{"results.csv", csv}}}});
    std::printf("sweep_demo: %zu configurations on %d rank(s) in %.3f s\n", configurations.size(), mpi.size(),
                seconds);
  } catch (const beatsim::sweep::SweepError& e) {
    if (mpi.rank() == 0) std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
