// mesh/io.cpp
#include "mesh/io.hpp"

// MeshIO.hh must come before any mesh type is used (OpenMesh's documented include order).
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::mesh {
namespace {

std::ofstream open_out(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot open for writing");
  out.precision(std::numeric_limits<double>::max_digits10);
  return out;
}

std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The value of attribute `key` in the XML tag text, or "" when absent.
template <class T>
std::vector<T> numbers(const std::string& text, const std::filesystem::path& file, const std::string& what) {
  std::istringstream in(text);
  std::vector<T> v;
  T x;
  while (in >> x) v.push_back(x);
  if (!in.eof()) throw std::invalid_argument(file.string() + ": " + what + ": not a list of numbers");
  return v;
}

}  // namespace

void write_tetgen(const TetMesh& mesh, const std::filesystem::path& base) {
  std::filesystem::path node_file = base, ele_file = base;
  node_file += ".node";
  ele_file += ".ele";
  std::ofstream node = open_out(node_file);
  node << "# beatsim mesh, mm, zero-based\n" << mesh.node_count() << " 3 0 0\n";
  for (int i = 0; i < mesh.node_count(); ++i)
    node << i << " " << mesh.nodes(i, 0) << " " << mesh.nodes(i, 1) << " " << mesh.nodes(i, 2) << "\n";
  std::ofstream ele = open_out(ele_file);
  ele << "# beatsim mesh, zero-based; 10-node tets in VTK_QUADRATIC_TETRA order\n"
      << mesh.tet_count() << " " << mesh.tets.cols() << " 0\n";
  for (int t = 0; t < mesh.tet_count(); ++t) {
    ele << t;
    for (int k = 0; k < mesh.tets.cols(); ++k) ele << " " << mesh.tets(t, k);
    ele << "\n";
  }
  if (!node || !ele) throw std::runtime_error(base.string() + ".node/.ele: write failed");
}

namespace {

// Numbers of a TetGen file with '#' comments removed.
std::vector<double> tetgen_numbers(const std::filesystem::path& file) {
  std::istringstream in(slurp(file));
  std::string line, all;
  while (std::getline(in, line)) all += line.substr(0, line.find('#')) + "\n";
  return numbers<double>(all, file, "contents");
}

}  // namespace

TetMesh read_tetgen(const std::filesystem::path& base) {
  std::filesystem::path node_file = base, ele_file = base;
  node_file += ".node";
  ele_file += ".ele";
  const auto nv = tetgen_numbers(node_file);
  if (nv.size() < 4 || nv[1] != 3)
    throw std::invalid_argument(node_file.string() + ": header must be \"N 3 attrs markers\"");
  const long np = static_cast<long>(nv[0]);
  const long per = 4 + static_cast<long>(nv[2]) + static_cast<long>(nv[3]);
  if (np < 0 || static_cast<long>(nv.size()) != 4 + np * per)
    throw std::invalid_argument(node_file.string() + ": expected " + std::to_string(np) + " node lines");
  TetMesh mesh;
  mesh.nodes.resize(np, 3);
  const long first = np > 0 ? static_cast<long>(nv[4]) : 0;
  if (first != 0 && first != 1)
    throw std::invalid_argument(node_file.string() + ": numbering must start at 0 or 1");
  for (long i = 0; i < np; ++i)
    for (int k = 0; k < 3; ++k) mesh.nodes(i, k) = nv[static_cast<std::size_t>(4 + i * per + 1 + k)];
  const auto ev = tetgen_numbers(ele_file);
  if (ev.size() < 3 || (ev[1] != 4 && ev[1] != 10))
    throw std::invalid_argument(ele_file.string() + ": header must be \"T 4|10 attrs\"");
  const long nt = static_cast<long>(ev[0]);
  const int nodes_per = static_cast<int>(ev[1]);
  const long eper = 1 + nodes_per + static_cast<long>(ev[2]);
  if (nt < 0 || static_cast<long>(ev.size()) != 3 + nt * eper)
    throw std::invalid_argument(ele_file.string() + ": expected " + std::to_string(nt) + " element lines");
  mesh.tets.resize(nt, nodes_per);
  for (long t = 0; t < nt; ++t)
    for (int k = 0; k < nodes_per; ++k) {
      const long id = static_cast<long>(ev[static_cast<std::size_t>(3 + t * eper + 1 + k)]) - first;
      if (id < 0 || id >= np) throw std::invalid_argument(ele_file.string() + ": node id out of range");
      mesh.tets(t, k) = static_cast<int>(id);
    }
  return mesh;
}

void write_surface(const Surface& surface, const std::filesystem::path& file) {
  if (!OpenMesh::IO::write_mesh(surface.mesh, file.string()))
    throw std::runtime_error(file.string() +
                             ": OpenMesh could not write it (unknown extension or I/O error)");
}

}  // namespace beatsim::mesh
