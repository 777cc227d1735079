// mesh/tetgen_mesher.cpp
// The only file that includes tetgen.h (its REAL macro clashes with OpenCV).
#include "mesh/tetgen_mesher.hpp"

#include <tetgen.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace beatsim::mesh {
namespace {

// TetGen 1.5 error codes thrown as int by tetrahedralize() (tetgen.cxx, terminatetetgen).
std::string tetgen_reason(int code) {
  switch (code) {
    case 1:
      return "out of memory";
    case 2:
      return "internal error";
    case 3:
      return "a self-intersection in the input boundary";
    case 4:
      return "a very small input feature size (points or edges nearly touching)";
    case 5:
      return "two very close input facets";
    case 10:
      return "an input error (a facet or polygon that is not valid)";
    default:
      return "error code " + std::to_string(code);
  }
}

std::string switches(const TetgenOptions& o, bool has_sizes) {
  std::ostringstream s;
  s.precision(17);
  // p: PLC input; z: zero-based indices; Q: quiet; q: quality bound (Shewchuk's radius-edge ratio).
  s << "pzQq" << o.radius_edge_ratio;
  if (o.min_dihedral_deg > 0) s << "/" << o.min_dihedral_deg;
  if (o.max_volume > 0) s << "a" << o.max_volume;
  if (o.preserve_boundary) s << "Y";
  if (has_sizes) s << "m";
  if (o.order == 2) s << "o2";
  return s.str();
}

// VTK_QUADRATIC_TETRA edge order (tet_mesh.hpp). TetGen's own -o2 order is not documented in the
// 1.5 header, so the mid-edge nodes are matched to edges by position, which cannot go wrong.
constexpr std::array<std::array<int, 2>, 6> kVtkEdges{{{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}};

}  // namespace

TetMesh tetrahedralize_plc(const Plc& plc, const TetgenOptions& options) {
  if (!(options.radius_edge_ratio >= 1.0) || !std::isfinite(options.radius_edge_ratio))
    throw std::invalid_argument("tetgen: radius_edge_ratio " + std::to_string(options.radius_edge_ratio) +
                                " must be >= 1 (TetGen does not terminate below ~1.1)");
  if (options.order != 1 && options.order != 2)
    throw std::invalid_argument("tetgen: order " + std::to_string(options.order) + " must be 1 or 2");
  if (!(options.max_volume >= 0) || !std::isfinite(options.max_volume))
    throw std::invalid_argument("tetgen: max_volume must be finite and >= 0");
  const int np = static_cast<int>(plc.points.rows());
  const bool has_sizes = plc.point_sizes.size() > 0;
  if (has_sizes && plc.point_sizes.size() != np)
    throw std::invalid_argument("tetgen: point_sizes must have one entry per point");
  if (!plc.points.allFinite() || (has_sizes && !plc.point_sizes.allFinite()))
    throw std::invalid_argument("tetgen: non-finite input point or size");

  // Validate before allocating: tetgenio's destructor walks every facet it was given.
  if (plc.facets.empty()) throw std::invalid_argument("tetgen: the PLC has no facets");
  for (std::size_t f = 0; f < plc.facets.size(); ++f) {
    if (plc.facets[f].empty() || plc.facets[f][0].size() < 3)
      throw std::invalid_argument("tetgen: facet " + std::to_string(f) + " has no outline polygon");
    for (const auto& poly : plc.facets[f]) {
      if (poly.empty())
        throw std::invalid_argument("tetgen: facet " + std::to_string(f) + " has an empty polygon");
      for (int id : poly)
        if (id < 0 || id >= np)
          throw std::invalid_argument("tetgen: facet " + std::to_string(f) + " refers to point " +
                                      std::to_string(id) + " of " + std::to_string(np));
    }
  }

  tetgenio in;  // frees its arrays with delete[] on destruction
  in.firstnumber = 0;
  in.numberofpoints = np;
  in.pointlist = new REAL[3 * np];
  for (int i = 0; i < np; ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = plc.points(i, k);
  if (has_sizes) {
    in.numberofpointmtrs = 1;
    in.pointmtrlist = new REAL[np];
    for (int i = 0; i < np; ++i) in.pointmtrlist[i] = plc.point_sizes(i);
  }
  const int nf = static_cast<int>(plc.facets.size());
  in.numberoffacets = nf;
  in.facetlist = new tetgenio::facet[nf];
  in.facetmarkerlist = new int[nf];
  for (int f = 0; f < nf; ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    const auto& polys = plc.facets[f];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    facet.numberofpolygons = static_cast<int>(polys.size());
    facet.polygonlist = new tetgenio::polygon[polys.size()];
    in.facetmarkerlist[f] = f + 1;
    for (std::size_t p = 0; p < polys.size(); ++p) {
      tetgenio::polygon& poly = facet.polygonlist[p];
      poly.numberofvertices = static_cast<int>(polys[p].size());
      poly.vertexlist = new int[polys[p].size()];
      for (std::size_t v = 0; v < polys[p].size(); ++v) poly.vertexlist[v] = polys[p][v];
    }
  }

  tetgenio out;
  tetgenbehavior behaviour;
  std::string sw = switches(options, has_sizes);
  if (!behaviour.parse_commandline(sw.data()))
    throw std::invalid_argument("tetgen: bad switches \"" + sw + "\"");
  try {
    tetrahedralize(&behaviour, &in, &out);
  } catch (int code) {
    throw std::invalid_argument("tetgen: failed on the input boundary: " + tetgen_reason(code));
  }
  if (out.numberoftetrahedra <= 0 || out.numberofpoints < np)
    throw std::invalid_argument("tetgen: produced no tetrahedra (is the boundary closed?)");

  TetMesh mesh;
  mesh.nodes.resize(out.numberofpoints, 3);
  for (int i = 0; i < out.numberofpoints; ++i)
    for (int k = 0; k < 3; ++k) mesh.nodes(i, k) = out.pointlist[3 * i + k];
  // TetGen keeps input points first, in input order and untouched (-p without duplicates);
  // check it rather than trust it, since tracked dots rely on it.
  if ((mesh.nodes.topRows(np) - plc.points).cwiseAbs().maxCoeff() != 0.0)
    throw std::logic_error("tetgen: input points were not kept in order (duplicate input points?)");

  const int corners = out.numberofcorners;
  const int nt = out.numberoftetrahedra;
  mesh.tets.resize(nt, options.order == 2 ? 10 : 4);
  for (int t = 0; t < nt; ++t) {
    std::array<int, 4> c{};
    for (int k = 0; k < 4; ++k) c[static_cast<std::size_t>(k)] = out.tetrahedronlist[t * corners + k];
    const Eigen::Vector3d x0 = mesh.nodes.row(c[0]), x1 = mesh.nodes.row(c[1]), x2 = mesh.nodes.row(c[2]),
                          x3 = mesh.nodes.row(c[3]);
    if ((x1 - x0).cross(x2 - x0).dot(x3 - x0) < 0) std::swap(c[0], c[1]);
    for (int k = 0; k < 4; ++k) mesh.tets(t, k) = c[static_cast<std::size_t>(k)];
    if (options.order != 2) continue;
    for (std::size_t e = 0; e < kVtkEdges.size(); ++e) {
      const Eigen::Vector3d mid =
          0.5 * (mesh.nodes.row(c[kVtkEdges[e][0]]) + mesh.nodes.row(c[kVtkEdges[e][1]])).transpose();
      int best = -1;
      double best_d = 0;
      for (int k = 4; k < 10; ++k) {
        const int id = out.tetrahedronlist[t * corners + k];
        const double d = (mesh.nodes.row(id).transpose() - mid).squaredNorm();
        if (best < 0 || d < best_d) best = id, best_d = d;
      }
      const double scale =
          (mesh.nodes.row(c[kVtkEdges[e][0]]) - mesh.nodes.row(c[kVtkEdges[e][1]])).squaredNorm();
      if (best_d > 1e-20 * scale + 1e-24) throw std::logic_error("tetgen: a mid-edge node is off its edge");
      mesh.tets(t, 4 + static_cast<int>(e)) = best;
    }
  }
  return mesh;
}

}  // namespace beatsim::mesh
