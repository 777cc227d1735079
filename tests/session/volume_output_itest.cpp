// The FEM volume output of a session (--vtk): the recorder hooked onto a real FEM stage, read
// back with VTK's own readers; and `beatsim session/view --vtk` end to end.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <string>

#include "apps/session/fem_stage.hpp"
#include "apps/session/frame_source.hpp"
#include "apps/session/stages.hpp"
#include "apps/session/volume_output.hpp"
#include "fem/stress.hpp"
#include "haptic/surface.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "render/vtk_io.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::session {
namespace {

using namespace beatsim::haptic;  // the servo core's values the stages fill
namespace fs = std::filesystem;

struct Grid {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  vtkUnstructuredGrid* grid = nullptr;
  explicit Grid(const fs::path& file) {
    reader->SetFileName(file.string().c_str());
    reader->Update();
    grid = reader->GetOutput();
  }
  vtkDataArray* points(const char* name) const { return grid->GetPointData()->GetArray(name); }
  vtkDataArray* cells(const char* name) const { return grid->GetCellData()->GetArray(name); }
};

// The volume of the last refresh equals that refresh's FEM state; the clamp is at rest, the
// pressed membrane is not; stress and von Mises are fem's stress recovery of that state.
TEST(VolumeOutput, RecordsTheFemStateOfEachKeptRefresh) {
  const fs::path dir = test::scratch_dir("volume_stage");
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  FemMembraneStage stage{scene, [](const Eigen::Vector3d&, double) { return Eigen::Vector3d::Zero(); }, 6};
  auto rec = attach_volume_recorder(stage, dir, 10);  // at most one step per 0.1 s
  const haptic::SurfacePoint under = haptic::closest_point(stage.surface(), {0.5, 0.5, 0}, 10);
  haptic::ContactModel out;
  Eigen::VectorXd last_u;
  double last_t = 0;
  // Refreshes at 30 Hz for 0.5 s with a growing push: kept at t = 0, 0.1, 0.2, 0.3, 0.4 (5 steps;
  // 1/30 s steps land on the 0.1 s marks within rounding, so count from the times themselves).
  int expected = 0;
  double kept_t = -1;
  for (int k = 0; k <= 15; ++k) {
    const double t = k / 30.0;
    haptic::ContactFeedback fb;
    fb.contact = true;
    fb.triangle = under.triangle;
    fb.bary = under.bary;
    fb.force_on_tissue = {0, 0, -0.1 * (k + 1)};
    fb.stylus = {0.5, 0.5, -1};
    stage.refresh(t, fb, static_cast<std::uint64_t>(k + 1), out);
    if (kept_t < 0 || t - kept_t >= 0.1 - 1e-9) {
      ++expected;
      kept_t = t;
      last_u = stage.state().u;
      last_t = t;
    }
  }
  rec->close();
  EXPECT_EQ(rec->written(), static_cast<std::size_t>(expected));
  EXPECT_EQ(rec->dropped(), 0u);
  ASSERT_GE(expected, 5);

  const auto steps = render::read_pvd(dir / "volume.pvd");
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(expected));
  for (std::size_t k = 1; k < steps.size(); ++k) EXPECT_GT(steps[k].first, steps[k - 1].first);
  EXPECT_DOUBLE_EQ(steps.back().first, last_t);

  const mesh::TetMesh& m = stage.model().mesh();
  Grid g(steps.back().second);
  ASSERT_EQ(g.grid->GetNumberOfPoints(), m.node_count());
  ASSERT_EQ(g.grid->GetNumberOfCells(), m.tet_count());
  vtkDataArray* u = g.points("displacement");
  vtkDataArray* s = g.cells("stress");
  vtkDataArray* e = g.cells("strain");
  vtkDataArray* vm = g.cells("von_mises");
  ASSERT_TRUE(u && s && e && vm);
  ASSERT_EQ(u->GetNumberOfComponents(), 3);
  ASSERT_EQ(s->GetNumberOfComponents(), 6);
  ASSERT_EQ(e->GetNumberOfComponents(), 6);
  ASSERT_EQ(s->GetNumberOfTuples(), m.tet_count());
  ASSERT_EQ(vm->GetNumberOfTuples(), m.tet_count());
  double max_u = 0;
  for (int n = 0; n < m.node_count(); ++n)
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(u->GetComponent(n, c), last_u(3 * n + c)) << "node " << n;
      max_u = std::max(max_u, std::abs(u->GetComponent(n, c)));
    }
  EXPECT_GT(max_u, 1e-3);  // pressed with 1.6 N: a visible dent
  for (int n : m.set("clamp"))
    for (int c = 0; c < 3; ++c) EXPECT_EQ(u->GetComponent(n, c), 0.0) << "clamp node " << n;
  const Eigen::VectorXd vm_fem = fem::element_von_mises(m, scene.material, last_u);
  const Eigen::MatrixXd s_fem = fem::element_stresses(m, scene.material, last_u);  // xx yy zz yz xz xy
  for (int t = 0; t < m.tet_count(); ++t) {
    EXPECT_NEAR(vm->GetComponent(t, 0), vm_fem(t), 1e-12 * (1 + vm_fem(t)));
    EXPECT_NEAR(s->GetComponent(t, 3), s_fem(t, 5), 1e-12 + 1e-12 * std::abs(s_fem(t, 5)));  // XY
    EXPECT_NEAR(s->GetComponent(t, 4), s_fem(t, 3), 1e-12 + 1e-12 * std::abs(s_fem(t, 3)));  // YZ
  }
  // The strain is the state's: Hooke's law on it gives the written stress (trace check, E, nu).
  const double E = scene.material.E, nu = scene.material.nu;
  for (int t = 0; t < m.tet_count(); t += 97) {
    const double tr_e = e->GetComponent(t, 0) + e->GetComponent(t, 1) + e->GetComponent(t, 2);
    const double tr_s = s->GetComponent(t, 0) + s->GetComponent(t, 1) + s->GetComponent(t, 2);
    EXPECT_NEAR(tr_s, E / (1 - 2 * nu) * tr_e, 1e-9 * (1 + std::abs(tr_s)));
    EXPECT_NEAR(s->GetComponent(t, 3), E / (1 + nu) * e->GetComponent(t, 3),
                1e-9 * (1 + std::abs(s->GetComponent(t, 3))));  // tensor shear: sigma = 2 G eps
  }
}

// The vision-driven stage (tracked dots as Dirichlet conditions, clamp held): a step is written
// per good tracked frame at the frame's session time, and it is the solver's state.
TEST(VolumeOutput, RecordsTheVisionDrivenState) {
  const fs::path dir = test::scratch_dir("volume_vision");
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  const mesh::TetMesh tets = mesh::make_mesh(scene);
  const std::vector<int> dots = tets.set("dots");
  FemVisionStage stage(tets, scene.material, tets.set("clamp"), dots, 6, "test");
  auto rec = attach_volume_recorder(stage, dir, 0);  // every good frame
  session::TrackedFrame frame;
  frame.valid = true;
  frame.point_valid.assign(dots.size(), 1);
  haptic::ContactFeedback fb;
  haptic::ContactModel out;
  const double a = scene.membrane.radius;
  for (int k = 0; k < 3; ++k) {  // rest, then the dots lifted by 0.2 and 0.4 mm (1 - r^2/a^2)^2
    frame.time = 0.04 * (k + 1);
    frame.sequence = static_cast<std::uint64_t>(k + 1);
    frame.points.clear();
    for (int n : dots) {
      const double r2 = tets.nodes.row(n).head<2>().squaredNorm() / (a * a);
      frame.points.emplace_back(tets.nodes.row(n).transpose() +
                                Eigen::Vector3d(0, 0, 0.2 * k * (1 - r2) * (1 - r2)));
    }
    ASSERT_TRUE(stage.update(frame, fb, frame.sequence, out));
  }
  rec->close();
  const auto steps = render::read_pvd(dir / "volume.pvd");
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_DOUBLE_EQ(steps[0].first, 0.04);
  EXPECT_DOUBLE_EQ(steps[2].first, 0.12);
  Grid g(steps.back().second);
  vtkDataArray* u = g.points("displacement");
  ASSERT_NE(u, nullptr);
  const Eigen::VectorXd& want = stage.solver().state().u;
  ASSERT_EQ(u->GetNumberOfTuples(), tets.node_count());
  for (int n = 0; n < tets.node_count(); ++n)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(u->GetComponent(n, c), want(3 * n + c)) << "node " << n;
  for (int n : tets.set("clamp")) EXPECT_EQ(u->GetTuple3(n)[2], 0.0) << "clamp node " << n;
  const int centre = dots.front();
  const double r2 = tets.nodes.row(centre).head<2>().squaredNorm() / (a * a);
  EXPECT_NEAR(u->GetTuple3(centre)[2], 0.4 * (1 - r2) * (1 - r2), 1e-9);  // the measured lift
}

TEST(VolumeOutput, RefusesAStageWithoutAVolumeMesh) {
  const mesh::Scene scene = mesh::load_scene("membrane", {});
  SessionStageOptions options;
  options.vision = VisionKind::scripted;
  options.model = ModelKind::synthetic;
  const SessionStages synthetic = make_session_stages(scene, options, nullptr);
  EXPECT_THROW(attach_volume_recorder(synthetic, test::scratch_dir("volume_none"), 10),
               std::invalid_argument);
}

TEST(VolumeOutputCli, SessionWritesAVolumeSeriesParaViewOpens) {
  const fs::path dir = test::scratch_dir("volume_cli_session");
  const auto r = test::run_beatsim(
      "session --scene membrane --set mesh.edge_length=8 --vision scripted --model fem --no-realtime "
      "--duration 1.2 --vtk-rate 5 --vtk '" +
      (dir / "vol").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto steps = render::read_pvd(dir / "vol" / "volume.pvd");
  // 5 Hz over 1.2 s: at most 7 steps (t = 0, 0.2, ... 1.2); at least 3 even when refreshes lag.
  ASSERT_GE(steps.size(), 3u) << r.out;
  ASSERT_LE(steps.size(), 7u);
  EXPECT_NE(r.out.find("volume " + (dir / "vol" / "volume.pvd").string() + ": " +
                       std::to_string(steps.size()) + " steps"),
            std::string::npos)
      << r.out;
  const mesh::TetMesh m = mesh::make_mesh(mesh::load_scene("membrane", {"mesh.edge_length=8"}));
  double max_u = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (k > 0) {
      EXPECT_GE(steps[k].first - steps[k - 1].first, 0.2 - 1e-9);  // the rate cap, true times
    }
    EXPECT_LE(steps[k].first, 1.2 + 0.1);
    Grid g(steps[k].second);
    ASSERT_EQ(g.grid->GetNumberOfPoints(), m.node_count());
    ASSERT_EQ(g.grid->GetNumberOfCells(), m.tet_count());
    vtkDataArray* u = g.points("displacement");
    ASSERT_TRUE(u && g.cells("stress") && g.cells("strain") && g.cells("von_mises"));
    ASSERT_EQ(g.cells("von_mises")->GetNumberOfTuples(), m.tet_count());
    for (vtkIdType n = 0; n < u->GetNumberOfTuples(); ++n) max_u = std::max(max_u, u->GetTuple3(n)[2]);
  }
  EXPECT_GT(max_u, 0.1);  // the scripted beat lifts the membrane (1.5 mm): the steps are not rest
}

TEST(VolumeOutputCli, ViewOffscreenWritesAVolumeSeries) {
  const fs::path dir = test::scratch_dir("volume_cli_view");
  const auto r = test::run_beatsim(
      "view --scene membrane --set mesh.edge_length=8 --vision scripted --no-realtime --offscreen "
      "--width 200 --height 150 --duration 1.0 --vtk '" +
      (dir / "vol").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto steps = render::read_pvd(dir / "vol" / "volume.pvd");
  ASSERT_GE(steps.size(), 3u) << r.out;
  for (std::size_t k = 1; k < steps.size(); ++k) EXPECT_GT(steps[k].first, steps[k - 1].first);
  Grid g(steps.back().second);
  EXPECT_GT(g.grid->GetNumberOfCells(), 0);
  EXPECT_TRUE(g.points("displacement") && g.cells("von_mises"));
}

TEST(VolumeOutputCli, BadVolumeOptionsExitWithTwo) {
  const fs::path dir = test::scratch_dir("volume_cli_bad");
  auto r = test::run_beatsim(
      "session --scene membrane --vision scripted --model synthetic --duration 0.2 "
      "--no-realtime --vtk '" +
      (dir / "a").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--vtk"), std::string::npos) << r.err;
  r = test::run_beatsim(
      "session --scene membrane --vision scripted --set mesh.edge_length=8 --duration 0.2 "
      "--no-realtime --vtk-rate -1 --vtk '" +
      (dir / "b").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--vtk-rate"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace beatsim::session
