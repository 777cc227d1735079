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
std::string attribute(const std::string& tag, const std::string& key) {
  std::string pat(" ");  // appended, not "x" + string: GCC 12 -Wrestrict false positive
  pat.append(key).append("=\"");
  const auto at = tag.find(pat);
  if (at == std::string::npos) return {};
  const auto start = at + pat.size();
  return tag.substr(start, tag.find('"', start) - start);
}

struct XmlArray {
  std::string name;
  std::string body;
};

// Every <DataArray ...>body</DataArray> of the document, in order.
std::vector<XmlArray> data_arrays(const std::string& doc) {
  std::vector<XmlArray> arrays;
  for (std::size_t at = doc.find("<DataArray"); at != std::string::npos;
       at = doc.find("<DataArray", at + 1)) {
    const auto tag_end = doc.find('>', at);
    const auto close = doc.find("</DataArray>", tag_end);
    if (tag_end == std::string::npos || close == std::string::npos) break;
    const std::string tag = doc.substr(at, tag_end - at);
    arrays.push_back({attribute(tag, "Name"), doc.substr(tag_end + 1, close - tag_end - 1)});
  }
  return arrays;
}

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

void write_vtu(const TetMesh& mesh, const std::filesystem::path& file) {
  std::ofstream out = open_out(file);
  const int nv = mesh.tets.cols();
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
      << "<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << mesh.node_count() << "\" NumberOfCells=\"" << mesh.tet_count()
      << "\">\n";
  out << "<PointData>\n";
  for (const auto& [name, ids] : mesh.node_sets) {
    std::vector<int> index(static_cast<std::size_t>(mesh.node_count()), -1);
    for (std::size_t k = 0; k < ids.size(); ++k)
      index[static_cast<std::size_t>(ids[k])] = static_cast<int>(k);
    out << "<DataArray type=\"Int32\" Name=\"set:" << name << "\" format=\"ascii\">\n";
    for (int v : index) out << v << "\n";
    out << "</DataArray>\n";
  }
  out << "</PointData>\n<Points>\n<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (int i = 0; i < mesh.node_count(); ++i)
    out << mesh.nodes(i, 0) << " " << mesh.nodes(i, 1) << " " << mesh.nodes(i, 2) << "\n";
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (int t = 0; t < mesh.tet_count(); ++t) {
    for (int k = 0; k < nv; ++k) out << mesh.tets(t, k) << (k + 1 < nv ? " " : "\n");
  }
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (int t = 0; t < mesh.tet_count(); ++t) out << static_cast<long long>(t + 1) * nv << "\n";
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int t = 0; t < mesh.tet_count(); ++t) out << (nv == 10 ? 24 : 10) << "\n";
  out << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

TetMesh read_vtu(const std::filesystem::path& file) {
  const std::string doc = slurp(file);
  const auto piece_at = doc.find("<Piece");
  if (doc.find("type=\"UnstructuredGrid\"") == std::string::npos || piece_at == std::string::npos)
    throw std::invalid_argument(file.string() + ": not a VTK XML UnstructuredGrid");
  const std::string piece = doc.substr(piece_at, doc.find('>', piece_at) - piece_at);
  const std::string np_text = attribute(piece, "NumberOfPoints"), nc_text = attribute(piece, "NumberOfCells");
  if (np_text.empty() || nc_text.empty())
    throw std::invalid_argument(file.string() + ": Piece lacks NumberOfPoints or NumberOfCells");
  const long np = std::stol(np_text);
  const long nc = std::stol(nc_text);
  TetMesh mesh;
  std::vector<long long> conn, offsets, types;
  bool have_points = false;
  for (const auto& a : data_arrays(doc)) {
    if (a.name == "Points") {
      const auto xyz = numbers<double>(a.body, file, "Points");
      if (static_cast<long>(xyz.size()) != 3 * np)
        throw std::invalid_argument(file.string() + ": Points: expected " + std::to_string(3 * np) +
                                    " numbers");
      mesh.nodes.resize(np, 3);
      for (long i = 0; i < np; ++i)
        for (int k = 0; k < 3; ++k) mesh.nodes(i, k) = xyz[static_cast<std::size_t>(3 * i + k)];
      have_points = true;
    } else if (a.name == "connectivity") {
      conn = numbers<long long>(a.body, file, "connectivity");
    } else if (a.name == "offsets") {
      offsets = numbers<long long>(a.body, file, "offsets");
    } else if (a.name == "types") {
      types = numbers<long long>(a.body, file, "types");
    } else if (a.name.rfind("set:", 0) == 0) {
      const auto index = numbers<long long>(a.body, file, a.name);
      if (static_cast<long>(index.size()) != np)
        throw std::invalid_argument(file.string() + ": " + a.name + ": expected one value per point");
      std::vector<int> ids;
      for (long i = 0; i < np; ++i) {
        const long long k = index[static_cast<std::size_t>(i)];
        if (k < -1 || k >= np)
          throw std::invalid_argument(file.string() + ": " + a.name + ": index out of range");
        if (k < 0) continue;
        if (static_cast<long long>(ids.size()) <= k) ids.resize(static_cast<std::size_t>(k + 1), -1);
        ids[static_cast<std::size_t>(k)] = static_cast<int>(i);
      }
      for (int id : ids)
        if (id < 0) throw std::invalid_argument(file.string() + ": " + a.name + ": indices are not 0..n-1");
      mesh.node_sets[a.name.substr(4)] = ids;
    }
  }
  if (!have_points) throw std::invalid_argument(file.string() + ": no Points array");
  if (static_cast<long>(types.size()) != nc || static_cast<long>(offsets.size()) != nc)
    throw std::invalid_argument(file.string() + ": Cells: types/offsets do not match NumberOfCells");
  const int nv = nc > 0 && types[0] == 24 ? 10 : 4;
  mesh.tets.resize(nc, nv);
  for (long t = 0; t < nc; ++t) {
    const auto ts = static_cast<std::size_t>(t);
    if (types[ts] != (nv == 10 ? 24 : 10) || offsets[ts] != (t + 1) * nv)
      throw std::invalid_argument(file.string() + ": cell " + std::to_string(t) +
                                  ": only all-linear (10) or all-quadratic (24) tetrahedra are read");
    for (int k = 0; k < nv; ++k) {
      const long long id = conn.at(static_cast<std::size_t>(t * nv + k));
      if (id < 0 || id >= np)
        throw std::invalid_argument(file.string() + ": connectivity: node id out of range");
      mesh.tets(t, k) = static_cast<int>(id);
    }
  }
  return mesh;
}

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
