// beatsim mesh end to end: files written and readable, --stats figures, bad input exits 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "mesh/io.hpp"
#include "render/vtk_io.hpp"
#include "tests/support/run_command.hpp"

namespace beatsim::test {
namespace {

using ::testing::HasSubstr;

TEST(MeshCli, WritesVtuSurfacesAndStats) {
  const auto dir = scratch_dir("mesh_cli");
  const auto vtu = dir / "m.vtu", ply = dir / "skin.ply", paper = dir / "paper.off";
  const auto r = run_beatsim("mesh --scene membrane --set mesh.order=1 -o " + vtu.string() + " --surface " +
                             ply.string() + " --paper-surface " + paper.string() + " --tetgen " +
                             (dir / "m").string() + " --stats");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("nodes: "));
  EXPECT_THAT(r.out, HasSubstr("min_dihedral_deg: "));
  EXPECT_THAT(r.out, HasSubstr("(pi a^2 t)"));
  EXPECT_THAT(r.out, HasSubstr("set dots: 31"));
  const mesh::TetMesh m = render::read_vtu_mesh(vtu);
  EXPECT_EQ(m.order(), 1);
  EXPECT_EQ(m.set("rim").size(), 16u);
  EXPECT_THAT(r.out, HasSubstr("nodes: " + std::to_string(m.node_count()) + "\n"));
  EXPECT_EQ(mesh::read_tetgen(dir / "m").tets, m.tets);
  EXPECT_TRUE(std::filesystem::file_size(ply) > 0);
  EXPECT_THAT(slurp(paper), HasSubstr("47 76"));  // OFF header: 47 vertices, 76 triangles
}

TEST(MeshCli, HeartPatchAndTips) {
  const auto dir = scratch_dir("mesh_cli_heart");
  auto r = run_beatsim("mesh --scene heart_patch --stats");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("set tracked: 31"));
  r = run_beatsim("mesh --scene membrane --set mesh.order=1 --tip 10,0 --tip=-10,5 -o " +
                  (dir / "t.vtu").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(render::read_vtu_mesh(dir / "t.vtu").set("tip1").size() >= 13, true);
}

TEST(MeshCli, BadInputExitsTwoWithAReason) {
  auto r = run_beatsim("mesh --scene membrane --tip 38,0 --stats");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("crosses"));
  r = run_beatsim("mesh --scene membrane --tip ten,0 --stats");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--tip"));
  r = run_beatsim("mesh --scene heart_patch --paper-surface x.off");
  EXPECT_EQ(r.exit_code, 2);
  r = run_beatsim("mesh --scene membrane");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("nothing to do"));
  r = run_beatsim("mesh --scene membrane --set mesh.edge_length=-1 --stats");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("mesh.edge_length"));
}

}  // namespace
}  // namespace beatsim::test
