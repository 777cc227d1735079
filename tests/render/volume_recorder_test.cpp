// render::VolumeRecorder on its own: the rate cap, true times, bounded memory (drops, never
// waits) and errors from the writer thread.
#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "mesh/scene.hpp"
#include "render/preview_mesh.hpp"
#include "render/volume_recorder.hpp"
#include "render/vtk_io.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;

mesh::TetMesh small_mesh() { return preview_mesh(mesh::load_scene("membrane", {}), 3, 3, 1); }

// A displacement field that differs per time: u_z(node) = t * (node + 1) / N.
Eigen::VectorXd field(const mesh::TetMesh& m, double t) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * m.node_count());
  for (int n = 0; n < m.node_count(); ++n) u(3 * n + 2) = t * (n + 1) / m.node_count();
  return u;
}

TEST(VolumeRecorder, KeepsAtMostRateStatesPerSecondAtTheirTrueTimes) {
  const fs::path dir = test::scratch_dir("volume_recorder_rate");
  const mesh::TetMesh m = small_mesh();
  std::vector<double> kept;
  {
    VolumeRecorder rec(dir, m, {}, {.rate_hz = 4, .queue = 64});
    // Irregular model refresh times (as under load), one repeated and one going back.
    for (double t : {0.0, 0.1, 0.26, 0.26, 0.2, 0.5, 0.51, 0.77, 0.9, 1.3, 1.31})
      if (rec.offer(t, field(m, t))) kept.push_back(t);
    EXPECT_FALSE(rec.offer(std::numeric_limits<double>::quiet_NaN(), field(m, 2)));
    EXPECT_FALSE(rec.offer(5, Eigen::VectorXd::Zero(7)));  // wrong size
    rec.close();
    EXPECT_EQ(rec.written(), kept.size());
  }
  EXPECT_EQ(kept, (std::vector<double>{0.0, 0.26, 0.51, 0.77, 1.3}));
  const auto steps = read_pvd(dir / "volume.pvd");
  ASSERT_EQ(steps.size(), kept.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_DOUBLE_EQ(steps[k].first, kept[k]);
    vtkNew<vtkXMLUnstructuredGridReader> r;
    r->SetFileName(steps[k].second.c_str());
    r->Update();
    ASSERT_EQ(r->GetOutput()->GetNumberOfPoints(), m.node_count());
    vtkDataArray* u = r->GetOutput()->GetPointData()->GetArray("displacement");
    ASSERT_NE(u, nullptr);
    const Eigen::VectorXd want = field(m, kept[k]);
    for (int n = 0; n < m.node_count(); n += 5) EXPECT_EQ(u->GetComponent(n, 2), want(3 * n + 2));
  }
}

TEST(VolumeRecorder, DropsInsteadOfWaitingWhenTheWriterIsBehind) {
  const fs::path dir = test::scratch_dir("volume_recorder_drop");
  const mesh::TetMesh m = small_mesh();
  std::atomic<bool> release{false}, entered{false};
  VolumeRecorder rec(dir, m,
                     [&release, &entered](const mesh::TetMesh& mm, const Eigen::VectorXd& u) {
                       entered = true;
                       while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
                       VolumeFields f;
                       f.displacement = Eigen::MatrixX3d::Zero(mm.node_count(), 3);
                       f.displacement.col(2) = u(Eigen::seqN(2, mm.node_count(), 3));
                       return f;
                     },
                     {.rate_hz = 0, .queue = 2});
  // The writer holds one state (blocked), the queue two more; the rest are dropped at once.
  const auto t0 = std::chrono::steady_clock::now();
  int accepted = 0;
  for (int k = 0; k < 10; ++k) {
    accepted += rec.offer(0.1 * k, field(m, 0.1 * k)) ? 1 : 0;
    while (k == 0 && !entered) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // writer has it
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);  // no waiting
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(rec.dropped(), 7u);
  release = true;
  rec.close();
  EXPECT_EQ(rec.written(), 3u);
  EXPECT_EQ(read_pvd(dir / "volume.pvd").size(), 3u);
}

TEST(VolumeRecorder, ReportsTheWritersErrorOnClose) {
  const fs::path dir = test::scratch_dir("volume_recorder_error");
  const mesh::TetMesh m = small_mesh();
  VolumeRecorder rec(dir, m, [](const mesh::TetMesh& mm, const Eigen::VectorXd&) {
    VolumeFields f;
    f.displacement = Eigen::MatrixX3d::Constant(mm.node_count(), 3, std::nan(""));
    return f;
  });
  EXPECT_TRUE(rec.offer(0, field(m, 0)));
  EXPECT_THROW(rec.close(), std::invalid_argument);
  EXPECT_THROW(rec.close(), std::invalid_argument);  // still reported, no hang
}

TEST(VolumeRecorder, NamesABadRate) {
  try {
    VolumeRecorder rec(test::scratch_dir("volume_recorder_bad"), small_mesh(), {}, {.rate_hz = -1});
    FAIL() << "a negative rate was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--vtk-rate"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace beatsim::render
