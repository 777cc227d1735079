// VTK XML output read back with VTK's own readers and XML parser (not with our writers' code).
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkCellTypes.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "mesh/scene.hpp"
#include "render/preview_mesh.hpp"
#include "render/vtk_io.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;

// Kuhn-split mesh -> 10-node tets with mid-edge nodes in VTK order, built here independently.
mesh::TetMesh make_quadratic(const mesh::TetMesh& lin) {
  mesh::TetMesh q;
  q.nodes = lin.nodes;
  q.tets.resize(lin.tet_count(), 10);
  std::map<std::pair<int, int>, int> mid;
  std::vector<Eigen::RowVector3d> extra;
  const int edges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  for (int t = 0; t < lin.tet_count(); ++t) {
    for (int c = 0; c < 4; ++c) q.tets(t, c) = lin.tets(t, c);
    for (int e = 0; e < 6; ++e) {
      int a = lin.tets(t, edges[e][0]), b = lin.tets(t, edges[e][1]);
      auto key = std::minmax(a, b);
      auto [it, fresh] =
          mid.try_emplace({key.first, key.second}, lin.node_count() + static_cast<int>(extra.size()));
      if (fresh) extra.push_back(0.5 * (lin.nodes.row(a) + lin.nodes.row(b)));
      q.tets(t, 4 + e) = it->second;
    }
  }
  q.nodes.conservativeResize(lin.node_count() + static_cast<int>(extra.size()), 3);
  for (size_t i = 0; i < extra.size(); ++i) q.nodes.row(lin.node_count() + static_cast<int>(i)) = extra[i];
  return q;
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& f) {
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(f.c_str());
  r->Update();
  EXPECT_EQ(r->GetErrorCode(), 0);
  vtkSmartPointer<vtkUnstructuredGrid> g = r->GetOutput();
  return g;
}

TEST(VtkIo, VtuLinearAndQuadraticRoundTrip) {
  const fs::path dir = test::scratch_dir("vtk_io_vtu");
  const mesh::TetMesh lin = preview_mesh(mesh::load_scene("membrane"), 4, 3, 2);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const mesh::TetMesh& m : {lin, make_quadratic(lin)}) {
    VolumeFields f;
    f.displacement = Eigen::MatrixX3d::NullaryExpr(m.node_count(), 3, [&]() { return U(rng); });
    f.stress = Eigen::MatrixXd::NullaryExpr(m.tet_count(), 6, [&]() { return U(rng); });
    f.strain = Eigen::MatrixXd::NullaryExpr(m.tet_count(), 6, [&]() { return 1e-3 * U(rng); });
    const fs::path file = dir / ("order" + std::to_string(m.order()) + ".vtu");
    write_vtu(file, m, f);
    auto g = read_vtu(file);
    ASSERT_EQ(g->GetNumberOfPoints(), m.node_count());
    ASSERT_EQ(g->GetNumberOfCells(), m.tet_count());
    const int want = m.order() == 2 ? VTK_QUADRATIC_TETRA : VTK_TETRA;
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
      ASSERT_EQ(g->GetCellType(c), want);
      vtkIdList* ids = g->GetCell(c)->GetPointIds();
      for (int k = 0; k < m.tets.cols(); ++k) ASSERT_EQ(ids->GetId(k), m.tets(c, k));
    }
    vtkDataArray* u = g->GetPointData()->GetArray("displacement");
    ASSERT_NE(u, nullptr);
    ASSERT_EQ(u->GetNumberOfComponents(), 3);
    for (int i = 0; i < m.node_count(); ++i)
      for (int k = 0; k < 3; ++k) ASSERT_EQ(u->GetComponent(i, k), f.displacement(i, k));
    vtkDataArray* s = g->GetCellData()->GetArray("stress");
    vtkDataArray* e = g->GetCellData()->GetArray("strain");
    vtkDataArray* vm = g->GetCellData()->GetArray("von_mises");
    ASSERT_TRUE(s && e && vm);
    EXPECT_EQ(s->GetNumberOfComponents(), 6);
    for (int t = 0; t < m.tet_count(); ++t) {
      for (int k = 0; k < 6; ++k) ASSERT_EQ(s->GetComponent(t, k), f.stress(t, k));
      ASSERT_EQ(e->GetComponent(t, 2), f.strain(t, 2));
      // Von Mises from principal-invariant form J2 = (tr(s^2) - tr(s)^2/3)/2, vm = sqrt(3 J2).
      Eigen::Matrix3d S;
      S << f.stress(t, 0), f.stress(t, 3), f.stress(t, 5), f.stress(t, 3), f.stress(t, 1), f.stress(t, 4),
          f.stress(t, 5), f.stress(t, 4), f.stress(t, 2);
      const double J2 = 0.5 * ((S * S).trace() - S.trace() * S.trace() / 3);
      ASSERT_NEAR(vm->GetComponent(t, 0), std::sqrt(3 * J2), 1e-12);
    }
  }
}

// The mesh command's volume output: nodes, tets and ordered node sets come back exactly.
TEST(VtkIo, VtuMeshRoundTripKeepsNodesTetsAndOrderedSets) {
  const auto dir = test::scratch_dir("vtu_mesh");
  mesh::TetMesh m = preview_mesh(mesh::load_scene("membrane"), 4, 3, 2);
  m.node_sets["dots"] = {7, 2, 11};  // ordered: not sorted by node id
  m.node_sets["clamp"] = {0, 1, 3};
  VolumeFields sets;
  sets.node_sets = true;
  write_vtu(dir / "m.vtu", m, sets);
  const mesh::TetMesh back = read_vtu_mesh(dir / "m.vtu");
  EXPECT_EQ(back.nodes, m.nodes);  // exact: binary Float64
  EXPECT_EQ(back.tets, m.tets);
  EXPECT_EQ(back.node_sets, m.node_sets);
  // Without node_sets the file carries none (volume recordings stay as they were).
  write_vtu(dir / "plain.vtu", m);
  EXPECT_TRUE(read_vtu_mesh(dir / "plain.vtu").node_sets.empty());
  std::ofstream(dir / "junk.vtu") << "<VTKFile type=\"PolyData\"></VTKFile>";
  for (const char* bad : {"junk.vtu", "missing.vtu"}) {
    try {
      read_vtu_mesh(dir / bad);
      ADD_FAILURE() << bad << " was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(VtkIo, PointTensorsAndBadShapes) {
  const fs::path dir = test::scratch_dir("vtk_io_bad");
  const mesh::TetMesh m = preview_mesh(mesh::load_scene("heart_patch"), 2, 2, 1);
  VolumeFields f;
  f.tensors_at = At::points;
  f.von_mises = Eigen::VectorXd::LinSpaced(m.node_count(), 0, 1);
  write_vtu(dir / "p.vtu", m, f);
  auto g = read_vtu(dir / "p.vtu");
  ASSERT_NE(g->GetPointData()->GetArray("von_mises"), nullptr);
  EXPECT_EQ(g->GetPointData()->GetArray("von_mises")->GetComponent(m.node_count() - 1, 0), 1.0);

  VolumeFields wrong;
  wrong.displacement = Eigen::MatrixX3d::Zero(m.node_count() - 1, 3);
  try {
    write_vtu(dir / "w.vtu", m, wrong);
    FAIL() << "a short displacement array was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("displacement"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("w.vtu"), std::string::npos) << e.what();
  }
  VolumeFields nan;
  nan.displacement = Eigen::MatrixX3d::Zero(m.node_count(), 3);
  nan.displacement(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(write_vtu(dir / "n.vtu", m, nan), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "n.vtu"));
}

TEST(VtkIo, TrackedPointsKeepValidity) {
  const fs::path dir = test::scratch_dir("vtk_io_vtp");
  Eigen::MatrixX3d p(4, 3);
  p << 0, 0, 0, 15, 0, 0.5, 0, 10, -0.25, 15, 10, 1;
  const std::vector<std::uint8_t> valid{1, 0, 1, 1};
  write_points_vtp(dir / "dots.vtp", p, valid);
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName((dir / "dots.vtp").c_str());
  r->Update();
  vtkPolyData* poly = r->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), 4);
  EXPECT_EQ(poly->GetNumberOfVerts(), 4);
  vtkDataArray* v = poly->GetPointData()->GetArray("valid");
  ASSERT_NE(v, nullptr);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(v->GetComponent(i, 0), valid[static_cast<size_t>(i)]);
    double x[3];
    poly->GetPoint(i, x);
    EXPECT_EQ(x[2], p(i, 2));
  }
  EXPECT_THROW(write_points_vtp(dir / "bad.vtp", p, {1, 1}), std::invalid_argument);
}

TEST(VtkIo, PvdSeriesHasTrueTimesAndArrays) {
  const fs::path dir = test::scratch_dir("vtk_io_pvd");
  const mesh::TetMesh m = preview_mesh(mesh::load_scene("membrane"), 4, 4, 1);
  const Surface s = boundary_surface(m);
  const std::vector<double> times{0.0, 1.0 / 30, 0.07, 0.1333, 0.2};  // irregular, like real frames
  {
    PvdSeries series(dir / "surface.pvd");
    for (size_t i = 0; i < times.size(); ++i) {
      const fs::path file = dir / "surface" / ("frame_" + std::to_string(i) + ".vtp");
      Eigen::MatrixX3d p = s.vertices;
      p.col(2).array() -= times[i];
      Eigen::MatrixXd mag = Eigen::MatrixXd::Constant(p.rows(), 1, times[i]);
      write_surface_vtp(file, s, p, {{"displacement_magnitude", mag, At::points}});
      series.add(times[i], file);
    }
    EXPECT_THROW(series.add(0.1, dir / "x.vtp"), std::invalid_argument);  // going back in time
  }                                                                       // destructor writes the collection
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName((dir / "surface.pvd").c_str());
  ASSERT_EQ(parser->Parse(), 1);
  vtkXMLDataElement* root = parser->GetRootElement();
  ASSERT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  ASSERT_NE(coll, nullptr);
  ASSERT_EQ(coll->GetNumberOfNestedElements(), static_cast<int>(times.size()));
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = coll->GetNestedElement(i);
    double t = -1;
    ASSERT_EQ(ds->GetScalarAttribute("timestep", t), 1);
    EXPECT_EQ(t, times[static_cast<size_t>(i)]);
    vtkNew<vtkXMLPolyDataReader> r;
    r->SetFileName((dir / ds->GetAttribute("file")).c_str());
    r->Update();
    vtkPolyData* poly = r->GetOutput();
    ASSERT_EQ(poly->GetNumberOfPoints(), s.vertices.rows());
    ASSERT_EQ(poly->GetNumberOfPolys(), s.triangles.rows());
    vtkDataArray* a = poly->GetPointData()->GetArray("displacement_magnitude");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->GetComponent(0, 0), times[static_cast<size_t>(i)]);
    ASSERT_NE(poly->GetPointData()->GetArray("mesh_node"), nullptr);
  }
  // Our own reader agrees with VTK's parser.
  const auto entries = read_pvd(dir / "surface.pvd");
  ASSERT_EQ(entries.size(), times.size());
  EXPECT_EQ(entries[3].first, times[3]);
  const PolyFrame f = read_vtp(entries[4].second, "displacement_magnitude");
  EXPECT_EQ(f.values(0, 0), times[4]);
  EXPECT_NEAR(f.points(0, 2), s.vertices(0, 2) - times[4], 1e-12);
  EXPECT_THROW(read_pvd(dir / "missing.pvd"), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::render
