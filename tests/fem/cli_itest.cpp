// beatsim estimate and beatsim compare, end to end through the executable (short runs).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include "fem/model.hpp"
#include "fem/surface.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "tests/support/run_command.hpp"

namespace beatsim::fem {
namespace {

using test::run_beatsim;

std::vector<std::vector<double>> read_csv(const std::filesystem::path& p, std::string& header) {
  std::ifstream in(p);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    rows.emplace_back();
    while (std::getline(ss, f, ',')) rows.back().push_back(std::stod(f));
  }
  return rows;
}

TEST(EstimateCommand, ForcesFromSyntheticTracksAndFlaggedFrames) {
  const auto dir = test::scratch_dir("fem_estimate");
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=6"});
  const mesh::TetMesh m = mesh::make_mesh(scene);
  const FemModel model(m, scene.material, Constraints{}.clamp(m.node_sets.at("clamp")));
  FemState s = model.make_state();
  model.solve(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.constrained_dofs().size())),
              pressure_patch_load(m, m.node_sets.at("top"), {0, 0}, 1.5, 1.0, {0, 0, -1}), s);
  const auto& dots = m.node_sets.at("dots");
  std::ofstream t(dir / "tracks.csv");
  t << "frame,node,x,y,z,valid\n";
  const double F[] = {0, 0.5, 1.0, 1.5, 1.5, 1.5};
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.002);
  for (int f = 0; f < 6; ++f)
    for (std::size_t k = 0; k < dots.size(); ++k) {
      Eigen::Vector3d x = m.nodes.row(dots[k]).transpose() + F[f] * s.u.segment<3>(3 * dots[k]);
      for (int i = 0; i < 3; ++i) x(i) += noise(rng);
      if (f == 4 && k == 3)
        t << f << "," << dots[k] << ",nan,0,0,1\n";  // broken tracker: flagged
      else if (f == 5 && k == 5)
        t << f << "," << dots[k] << "," << x(0) + 30 << "," << x(1) << "," << x(2) << ",1\n";  // jump
      else
        t << f << "," << dots[k] << "," << x(0) << "," << x(1) << "," << x(2) << ",1\n";
    }
  t.close();
  const auto r = run_beatsim("estimate --scene membrane --set mesh.edge_length=6 --tracks '" +
                             (dir / "tracks.csv").string() + "' -o '" + (dir / "forces.csv").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("frame 4 flagged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 5 flagged"), std::string::npos) << r.err;
  std::string header;
  const auto rows = read_csv(dir / "forces.csv", header);
  EXPECT_EQ(header, "frame,force_fem_N,force_fem_regularised_N,force_roark_N,load_x_mm,load_y_mm");
  ASSERT_EQ(rows.size(), 6u);
  for (int f = 1; f <= 3; ++f) {
    EXPECT_NEAR(rows[static_cast<std::size_t>(f)][2], F[f], 0.05 * F[f]) << "frame " << f;
    EXPECT_GT(rows[static_cast<std::size_t>(f)][1], 0);
    EXPECT_GT(rows[static_cast<std::size_t>(f)][3], 0);
    EXPECT_LT(std::hypot(rows[static_cast<std::size_t>(f)][4], rows[static_cast<std::size_t>(f)][5]), 3.0);
  }
  EXPECT_EQ(rows[4][2], rows[3][2]);  // flagged: last good values
  EXPECT_EQ(rows[5][2], rows[3][2]);

  std::ofstream bad(dir / "bad.csv");
  bad << "frame,node,x,y\n0,1,0,0\n";
  bad.close();
  const auto rb = run_beatsim("estimate --tracks '" + (dir / "bad.csv").string() + "' -o '" +
                              (dir / "o.csv").string() + "'");
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_NE(rb.err.find("bad.csv:1"), std::string::npos) << rb.err;
  std::ofstream far(dir / "far.csv");
  far << "frame,node,x,y,z,valid\n0,99999999,0,0,0,1\n";
  far.close();
  const auto rf = run_beatsim("estimate --set mesh.edge_length=6 --tracks '" + (dir / "far.csv").string() +
                              "' -o '" + (dir / "o.csv").string() + "'");
  EXPECT_EQ(rf.exit_code, 2);
  EXPECT_NE(rf.err.find("99999999"), std::string::npos) << rf.err;
}

TEST(CompareCommand, WritesTheContractTableAndSummary) {
  const auto dir = test::scratch_dir("fem_compare");
  const auto r = run_beatsim("compare --scene membrane --quick --load-radii 0 --set mesh.edge_length=6 -o '" +
                             dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("[1/2]"), std::string::npos) << r.err;  // progress
  std::string header;
  const auto rows = read_csv(dir / "force_deflection.csv", header);
  EXPECT_EQ(header,
            "load_radius_mm,thickness_mm,tip_radius_mm,deflection_mm,force_fem_N,force_fem_rigid_tip_N,force_"
            "roark_N");
  ASSERT_EQ(rows.size(), 11u);  // 0:0.5:5
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 7u);
    EXPECT_EQ(row[2], 1.5);
    EXPECT_GE(row[5], row[4]);  // the rigid tip is stiffer
    if (row[3] > 0) {
      EXPECT_NEAR(row[4] / row[6], 1.0, 0.3);  // coarse mesh: same order as Roark
    }
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "summary.md"));
  {  // the summary says outright which meshes meet the 2 % floor
    std::ifstream md(dir / "summary.md");
    std::stringstream buffer;
    buffer << md.rdbuf();
    const std::string text = buffer.str();
    EXPECT_NE(text.find("## The 2 % floor"), std::string::npos) << text;
    EXPECT_NE(text.find("configurations meet it"), std::string::npos) << text;
    EXPECT_NE(text.find("Convergence meshes that meet it at p = 0: "), std::string::npos) << text;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "convergence.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "profiles.csv"));
  EXPECT_EQ(run_beatsim("compare --scene membrane --load-radii 50 -o '" + dir.string() + "'").exit_code, 2);
}

// A jump that persists (a dot re-identified 6 mm away for good) is flagged for two frames, then
// re-anchored; later frames are good again instead of flagged until the track returns.
TEST(EstimateCommand, APersistentJumpReanchorsInsteadOfStayingFlagged) {
  const auto dir = test::scratch_dir("fem_estimate_jump");
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=6"});
  const mesh::TetMesh m = mesh::make_mesh(scene);
  const auto& dots = m.node_sets.at("dots");
  std::ofstream t(dir / "tracks.csv");
  t << "frame,node,x,y,z,valid\n";
  for (int f = 0; f < 8; ++f)
    for (std::size_t k = 0; k < dots.size(); ++k) {
      Eigen::Vector3d x = m.nodes.row(dots[k]).transpose();
      x.z() -= 0.05 * std::min(f, 3);
      if (k == 5 && f >= 3) x.x() += 6.0;  // beyond --max-jump 5 from frame 3 on
      t << f << "," << dots[k] << "," << x(0) << "," << x(1) << "," << x(2) << ",1\n";
    }
  t.close();
  const auto r =
      run_beatsim("estimate --scene membrane --set mesh.edge_length=6 --reanchor-frames 3 --tracks '" +
                  (dir / "tracks.csv").string() + "' -o '" + (dir / "forces.csv").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("frame 3 flagged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 4 flagged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 5 re-anchored"), std::string::npos) << r.err;
  for (int f : {5, 6, 7})
    EXPECT_EQ(r.err.find("frame " + std::to_string(f) + " flagged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(2 flagged frames)"), std::string::npos) << r.err;
  EXPECT_EQ(run_beatsim("estimate --reanchor-frames 0 --tracks '" + (dir / "tracks.csv").string() + "' -o '" +
                        (dir / "o.csv").string() + "'")
                .exit_code,
            2);
}

}  // namespace
}  // namespace beatsim::fem
