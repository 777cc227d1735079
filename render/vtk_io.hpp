// render/vtk_io.hpp
// VTK XML output that ParaView (or any VTK reader) opens: .vtu volume meshes with their fields,
// .vtp surfaces and tracked points, and .pvd series with true timestamps (one animation).
// Symmetric tensors are 6-component arrays in VTK/ParaView order XX, YY, ZZ, XY, YZ, XZ.
// Every writer throws std::invalid_argument naming the file and the array when a shape does not
// match or a value is not finite (nothing non-finite leaves the module), std::runtime_error when
// the file cannot be written.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mesh/tet_mesh.hpp"
#include "render/boundary_surface.hpp"

namespace beatsim::render {

enum class At { points, cells };

// A named array: rows = #points or #cells, cols = components (1 scalar, 3 vector, 6 tensor).
struct Field {
  std::string name;
  Eigen::MatrixXd values;
  At at = At::points;
};

// The fields of one FEM state on a volume mesh; empty members are not written.
struct VolumeFields {
  Eigen::MatrixX3d displacement;  // #N by 3, mm (point data "displacement")
  Eigen::MatrixXd stress;         // #T or #N by 6, MPa ("stress")
  Eigen::MatrixXd strain;         // #T or #N by 6, dimensionless ("strain")
  Eigen::VectorXd von_mises;      // #T or #N, MPa ("von_mises"); computed from stress when empty
  At tensors_at = At::cells;      // where stress, strain and von_mises live
  std::vector<Field> extra;       // anything else (e.g. reaction forces)
  bool node_sets = false;  // each node set as an Int32 point array "set:<name>" (read_vtu_mesh reads them)
};

// Von Mises equivalent stress of each row of a #k by 6 Voigt stress (XX YY ZZ XY YZ XZ):
// sqrt(((s1-s2)^2 + (s2-s3)^2 + (s3-s1)^2)/2 + 3 (t12^2 + t23^2 + t13^2)).
Eigen::VectorXd von_mises(const Eigen::MatrixXd& stress);

// Compression of the binary appended data: zlib (smaller) or LZ4 (about half the CPU, files
// about 1.4x larger; ParaView and VTK's readers open both).
enum class Compression { zlib, lz4 };

// The project's one .vtu writer: VTK_TETRA cells for 4-node tets, VTK_QUADRATIC_TETRA for 10-node
// tets (TetMesh order is VTK's), rest positions, fields as point or cell data, node sets when
// asked (read_vtu_mesh reads them back). Binary appended, compressed.
void write_vtu(const std::filesystem::path& file, const mesh::TetMesh& mesh, const VolumeFields& fields = {},
               Compression compression = Compression::zlib);

// Reads a volume mesh back (what write_vtu writes, or any .vtu of linear or quadratic tets):
// nodes, tets and the "set:<name>" arrays as node sets, in set order. Throws std::invalid_argument
// naming the file and the problem.
mesh::TetMesh read_vtu_mesh(const std::filesystem::path& file);

// .vtp of a triangle surface at the given positions (#V by 3, or the surface's own when empty)
// with point/cell fields (rows #V or #F).
void write_surface_vtp(const std::filesystem::path& file, const Surface& surface,
                       const Eigen::MatrixX3d& positions = {}, const std::vector<Field>& fields = {});

// .vtp of tracked points (vertex cells) with an unsigned-char point array "valid" (1 tracked,
// 0 lost) and an integer "id"; invalid points are written at their (finite) last position.
void write_points_vtp(const std::filesystem::path& file, const Eigen::MatrixX3d& points,
                      const std::vector<std::uint8_t>& valid, const std::vector<Field>& fields = {});

// A .pvd collection: each add() names a data file (relative to the .pvd's folder, or absolute
// inside it) and its time in seconds; times must be finite and strictly increasing. The XML is
// rewritten by flush() and by the destructor; it references files, it does not write them.
class PvdSeries {
 public:
  explicit PvdSeries(std::filesystem::path pvd_file);
  ~PvdSeries();
  PvdSeries(const PvdSeries&) = delete;
  PvdSeries& operator=(const PvdSeries&) = delete;

  void add(double time_s, const std::filesystem::path& data_file, int part = 0);
  void flush() const;
  std::size_t size() const { return entries_.size(); }
  const std::filesystem::path& file() const { return file_; }

 private:
  struct Entry {
    double time;
    int part;
    std::string file;
  };
  std::filesystem::path file_;
  std::vector<Entry> entries_;
};

// Reads a .pvd written by PvdSeries (or ParaView): (time, absolute data file) in file order.
// Throws std::invalid_argument naming the file when it is missing or malformed.
std::vector<std::pair<double, std::filesystem::path>> read_pvd(const std::filesystem::path& pvd_file);

// Reads the point positions and one named point array of a .vtp (surface written above).
// Throws std::invalid_argument naming the file or the array.
struct PolyFrame {
  Eigen::MatrixX3d points;
  Eigen::MatrixXd values;  // #points by components of the requested array (0 cols when unnamed)
  Eigen::MatrixX3i triangles;
};
PolyFrame read_vtp(const std::filesystem::path& file, const std::string& point_array = {});

}  // namespace beatsim::render
