// render/vtk_io.cpp
#include "render/vtk_io.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "render/detail/vtk_convert.hpp"

namespace beatsim::render {
namespace fs = std::filesystem;
using detail::check_finite;
using detail::to_vtk_array;
using detail::to_vtk_points;

namespace {

void attach(vtkDataSet* data, const Field& f, const fs::path& file) {
  const auto rows = f.at == At::points ? data->GetNumberOfPoints() : data->GetNumberOfCells();
  if (f.values.rows() != rows || f.values.cols() < 1)
    throw std::invalid_argument(file.string() + ": array '" + f.name + "' has " +
                                std::to_string(f.values.rows()) + "x" + std::to_string(f.values.cols()) +
                                " values, expected " + std::to_string(rows) + " rows (" +
                                (f.at == At::points ? "points" : "cells") + ")");
  check_finite(f.values, file.string() + ": array '" + f.name + "'");
  auto array = to_vtk_array(f.name, f.values);
  if (f.at == At::points)
    data->GetPointData()->AddArray(array);
  else
    data->GetCellData()->AddArray(array);
}

template <typename Writer>
void write_xml(Writer* writer, const fs::path& file, Compression compression = Compression::zlib) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  writer->SetFileName(file.c_str());
  writer->SetDataModeToAppended();
  if (compression == Compression::lz4)
    writer->SetCompressorTypeToLZ4();
  else
    writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) throw std::runtime_error(file.string() + ": VTK could not write the file");
}

std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return {};
  const auto start = at + key.size();
  const auto end = tag.find('"', start);
  return end == std::string::npos ? std::string{} : tag.substr(start, end - start);
}

// Each node set as an Int32 point array "set:<name>": the node's index in the set, -1 outside, so
// ordered sets ("dots", "tracked") survive a round trip (read_vtu_mesh).
void add_node_sets(vtkUnstructuredGrid* grid, const mesh::TetMesh& mesh) {
  for (const auto& [name, ids] : mesh.node_sets) {
    vtkNew<vtkIntArray> a;
    a->SetName(("set:" + name).c_str());
    a->SetNumberOfTuples(mesh.node_count());
    a->Fill(-1);
    for (std::size_t k = 0; k < ids.size(); ++k) a->SetValue(ids[k], static_cast<int>(k));
    grid->GetPointData()->AddArray(a);
  }
}

}  // namespace

Eigen::VectorXd von_mises(const Eigen::MatrixXd& s) {
  if (s.cols() != 6)
    throw std::invalid_argument("von_mises: stress must have 6 Voigt columns, got " +
                                std::to_string(s.cols()));
  Eigen::VectorXd vm(s.rows());
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    const double a = s(i, 0) - s(i, 1), b = s(i, 1) - s(i, 2), c = s(i, 2) - s(i, 0);
    vm(i) = std::sqrt(0.5 * (a * a + b * b + c * c) +
                      3 * (s(i, 3) * s(i, 3) + s(i, 4) * s(i, 4) + s(i, 5) * s(i, 5)));
  }
  return vm;
}

void write_vtu(const fs::path& file, const mesh::TetMesh& mesh, const VolumeFields& fields,
               Compression compression) {
  const int cols = static_cast<int>(mesh.tets.cols());
  if (mesh.tet_count() > 0 && cols != 4 && cols != 10)
    throw std::invalid_argument(file.string() + ": tets must have 4 or 10 columns, got " +
                                std::to_string(cols));
  check_finite(mesh.nodes, file.string() + ": node positions");
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(to_vtk_points(mesh.nodes));
  const int type = cols == 10 ? VTK_QUADRATIC_TETRA : VTK_TETRA;
  grid->Allocate(mesh.tet_count());
  std::vector<vtkIdType> ids(static_cast<size_t>(cols));
  for (int t = 0; t < mesh.tet_count(); ++t) {
    for (int c = 0; c < cols; ++c) {
      const int v = mesh.tets(t, c);
      if (v < 0 || v >= mesh.node_count())
        throw std::invalid_argument(file.string() + ": tet " + std::to_string(t) + " references node " +
                                    std::to_string(v) + " of " + std::to_string(mesh.node_count()));
      ids[static_cast<size_t>(c)] = v;
    }
    grid->InsertNextCell(type, cols, ids.data());
  }
  if (fields.displacement.size() > 0) attach(grid, {"displacement", fields.displacement, At::points}, file);
  if (fields.stress.size() > 0) attach(grid, {"stress", fields.stress, fields.tensors_at}, file);
  if (fields.strain.size() > 0) attach(grid, {"strain", fields.strain, fields.tensors_at}, file);
  if (fields.von_mises.size() > 0)
    attach(grid, {"von_mises", fields.von_mises, fields.tensors_at}, file);
  else if (fields.stress.size() > 0 && fields.stress.cols() == 6)
    attach(grid, {"von_mises", von_mises(fields.stress), fields.tensors_at}, file);
  for (const Field& f : fields.extra) attach(grid, f, file);
  if (fields.node_sets) add_node_sets(grid, mesh);
  if (fields.displacement.size() > 0) grid->GetPointData()->SetActiveVectors("displacement");
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  write_xml(writer.Get(), file, compression);
}

void write_surface_vtp(const fs::path& file, const Surface& surface, const Eigen::MatrixX3d& positions,
                       const std::vector<Field>& fields) {
  const Eigen::MatrixX3d& p = positions.rows() > 0 ? positions : surface.vertices;
  if (p.rows() != surface.vertices.rows())
    throw std::invalid_argument(file.string() + ": " + std::to_string(p.rows()) +
                                " positions for a surface of " + std::to_string(surface.vertices.rows()) +
                                " vertices");
  check_finite(p, file.string() + ": surface positions");
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(to_vtk_points(p));
  poly->SetPolys(detail::to_vtk_triangles(surface.triangles, p.rows(), file.string()));
  if (!surface.mesh_nodes.empty()) {
    Eigen::MatrixXd node(static_cast<Eigen::Index>(surface.mesh_nodes.size()), 1);
    for (size_t i = 0; i < surface.mesh_nodes.size(); ++i)
      node(static_cast<Eigen::Index>(i), 0) = surface.mesh_nodes[i];
    vtkNew<vtkIntArray> ids;
    ids->SetName("mesh_node");
    ids->SetNumberOfValues(static_cast<vtkIdType>(surface.mesh_nodes.size()));
    for (size_t i = 0; i < surface.mesh_nodes.size(); ++i)
      ids->SetValue(static_cast<vtkIdType>(i), surface.mesh_nodes[i]);
    poly->GetPointData()->AddArray(ids);
  }
  for (const Field& f : fields) attach(poly, f, file);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  write_xml(writer.Get(), file);
}

void write_points_vtp(const fs::path& file, const Eigen::MatrixX3d& points,
                      const std::vector<std::uint8_t>& valid, const std::vector<Field>& fields) {
  if (valid.size() != static_cast<size_t>(points.rows()))
    throw std::invalid_argument(file.string() + ": 'valid' has " + std::to_string(valid.size()) +
                                " entries for " + std::to_string(points.rows()) + " points");
  check_finite(points, file.string() + ": tracked points");
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(to_vtk_points(points));
  vtkNew<vtkCellArray> verts;
  for (vtkIdType i = 0; i < points.rows(); ++i) verts->InsertNextCell(1, &i);
  poly->SetVerts(verts);
  vtkNew<vtkUnsignedCharArray> v;
  v->SetName("valid");
  vtkNew<vtkIntArray> id;
  id->SetName("id");
  for (size_t i = 0; i < valid.size(); ++i) {
    v->InsertNextValue(valid[i] ? 1 : 0);
    id->InsertNextValue(static_cast<int>(i));
  }
  poly->GetPointData()->AddArray(v);
  poly->GetPointData()->AddArray(id);
  for (const Field& f : fields) attach(poly, f, file);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  write_xml(writer.Get(), file);
}

PvdSeries::PvdSeries(fs::path pvd_file) : file_(std::move(pvd_file)) {
  if (file_.extension() != ".pvd")
    throw std::invalid_argument(file_.string() + ": a ParaView collection must end in .pvd");
}

PvdSeries::~PvdSeries() {
  try {
    flush();
  } catch (...) {  // a destructor must not throw; flush() explicitly to see the error
  }
}

void PvdSeries::add(double time_s, const fs::path& data_file, int part) {
  if (!std::isfinite(time_s))
    throw std::invalid_argument(file_.string() + ": timestep " + std::to_string(time_s) + " is not finite");
  if (!entries_.empty() && !(time_s > entries_.back().time) &&
      !(time_s == entries_.back().time && part != entries_.back().part))
    throw std::invalid_argument(file_.string() + ": timestep " + std::to_string(time_s) +
                                " is not after the previous one " + std::to_string(entries_.back().time));
  fs::path rel = data_file;
  if (data_file.is_absolute()) rel = fs::relative(data_file, fs::absolute(file_).parent_path());
  entries_.push_back({time_s, part, rel.generic_string()});
}

void PvdSeries::flush() const {
  if (file_.has_parent_path()) fs::create_directories(file_.parent_path());
  const fs::path tmp = file_.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(file_.string() + ": cannot write");
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    out << std::setprecision(std::numeric_limits<double>::max_digits10);
    for (const Entry& e : entries_)
      out << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"" << e.part << "\" file=\""
          << e.file << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
    if (!out) throw std::runtime_error(file_.string() + ": write failed");
  }
  fs::rename(tmp, file_);  // readers never see a half-written collection
}

std::vector<std::pair<double, fs::path>> read_pvd(const fs::path& pvd_file) {
  std::ifstream in(pvd_file);
  if (!in) throw std::invalid_argument(pvd_file.string() + ": cannot open the .pvd collection");
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  if (text.find("type=\"Collection\"") == std::string::npos)
    throw std::invalid_argument(pvd_file.string() + ": not a VTK Collection file");
  std::vector<std::pair<double, fs::path>> out;
  const fs::path dir = fs::absolute(pvd_file).parent_path();
  for (size_t at = text.find("<DataSet"); at != std::string::npos; at = text.find("<DataSet", at + 1)) {
    const auto end = text.find('>', at);
    if (end == std::string::npos) throw std::invalid_argument(pvd_file.string() + ": unterminated <DataSet>");
    const std::string tag = text.substr(at, end - at);
    const std::string t = attribute(tag, "timestep"), f = attribute(tag, "file");
    if (f.empty()) throw std::invalid_argument(pvd_file.string() + ": a <DataSet> has no file attribute");
    double time = 0;
    try {
      time = t.empty() ? static_cast<double>(out.size()) : std::stod(t);
    } catch (const std::exception&) {
      throw std::invalid_argument(pvd_file.string() + ": timestep '" + t + "' is not a number");
    }
    out.emplace_back(time, fs::path(f).is_absolute() ? fs::path(f) : dir / f);
  }
  return out;
}

PolyFrame read_vtp(const fs::path& file, const std::string& point_array) {
  if (!fs::exists(file)) throw std::invalid_argument(file.string() + ": no such .vtp file");
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || poly == nullptr)
    throw std::invalid_argument(file.string() + ": VTK could not read it as .vtp");
  PolyFrame f;
  const vtkIdType n = poly->GetNumberOfPoints();
  f.points.resize(n, 3);
  for (vtkIdType i = 0; i < n; ++i) {
    double p[3];
    poly->GetPoint(i, p);
    f.points.row(i) << p[0], p[1], p[2];
  }
  if (!point_array.empty()) {
    vtkDataArray* a = poly->GetPointData()->GetArray(point_array.c_str());
    if (a == nullptr) throw std::invalid_argument(file.string() + ": no point array '" + point_array + "'");
    f.values.resize(n, a->GetNumberOfComponents());
    for (vtkIdType i = 0; i < n; ++i)
      for (int c = 0; c < a->GetNumberOfComponents(); ++c) f.values(i, c) = a->GetComponent(i, c);
  }
  vtkCellArray* polys = poly->GetPolys();
  f.triangles.resize(polys->GetNumberOfCells(), 3);
  vtkIdType row = 0;
  vtkNew<vtkIdList> ids;
  for (polys->InitTraversal(); polys->GetNextCell(ids);) {
    if (ids->GetNumberOfIds() != 3)
      throw std::invalid_argument(file.string() + ": a polygon is not a triangle");
    for (int k = 0; k < 3; ++k) f.triangles(row, k) = static_cast<int>(ids->GetId(k));
    ++row;
  }
  return f;
}

mesh::TetMesh read_vtu_mesh(const fs::path& file) {
  if (!fs::exists(file)) throw std::invalid_argument(file.string() + ": no such .vtu file");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || grid == nullptr || grid->GetNumberOfPoints() == 0)
    throw std::invalid_argument(file.string() + ": VTK could not read it as a .vtu volume mesh");
  mesh::TetMesh m;
  const vtkIdType n = grid->GetNumberOfPoints(), cells = grid->GetNumberOfCells();
  m.nodes.resize(n, 3);
  for (vtkIdType i = 0; i < n; ++i) {
    double p[3];
    grid->GetPoint(i, p);
    m.nodes.row(i) << p[0], p[1], p[2];
  }
  const int type = cells > 0 ? grid->GetCellType(0) : VTK_TETRA;
  if (type != VTK_TETRA && type != VTK_QUADRATIC_TETRA)
    throw std::invalid_argument(file.string() + ": cells must be VTK_TETRA (10) or VTK_QUADRATIC_TETRA (24)");
  const int cols = type == VTK_QUADRATIC_TETRA ? 10 : 4;
  m.tets.resize(cells, cols);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < cells; ++c) {
    if (grid->GetCellType(c) != type)
      throw std::invalid_argument(file.string() + ": cell " + std::to_string(c) + " is of another type");
    grid->GetCellPoints(c, ids);
    for (int k = 0; k < cols; ++k) m.tets(c, k) = static_cast<int>(ids->GetId(k));
  }
  vtkPointData* pd = grid->GetPointData();
  for (int a = 0; a < pd->GetNumberOfArrays(); ++a) {
    const char* name = pd->GetArrayName(a);
    if (name == nullptr || std::string(name).rfind("set:", 0) != 0) continue;
    vtkDataArray* arr = pd->GetArray(a);
    std::vector<std::pair<long, int>> members;  // (index in the set, node)
    for (vtkIdType i = 0; i < n; ++i)
      if (const auto k = static_cast<long>(arr->GetComponent(i, 0)); k >= 0)
        members.emplace_back(k, static_cast<int>(i));
    std::sort(members.begin(), members.end());
    std::vector<int>& set = m.node_sets[std::string(name).substr(4)];
    for (const auto& [k, node] : members) set.push_back(node);
  }
  return m;
}

}  // namespace beatsim::render
