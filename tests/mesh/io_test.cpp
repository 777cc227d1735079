// Mesh files: TetGen round trips, surfaces through OpenMesh, bad files (.vtu: tests/render).
#include "mesh/io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <fstream>
#include <sstream>

#include "mesh/membrane.hpp"
#include "mesh/surface.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::mesh {
namespace {

using ::testing::HasSubstr;

TetMesh small_mesh(int order) {
  Scene s = load_scene("membrane");
  s.mesh.order = order;
  s.mesh.edge_length = 8;
  return make_membrane_mesh(s);
}

TEST(MeshIo, TetgenRoundTrip) {
  const auto dir = test::scratch_dir("mesh_io_tetgen");
  for (int order : {1, 2}) {
    const TetMesh m = small_mesh(order);
    write_tetgen(m, dir / "m");
    const TetMesh back = read_tetgen(dir / "m");
    EXPECT_EQ(back.nodes, m.nodes);
    EXPECT_EQ(back.tets, m.tets);
  }
  // One-based files with attributes and markers, as TetGen itself writes them.
  std::ofstream(dir / "t.node") << "4 3 1 1\n1 0 0 0 7 1\n2 1 0 0 7 1\n3 0 1 0 7 1\n4 0 0 1 7 1\n";
  std::ofstream(dir / "t.ele") << "# one tet\n1 4 1\n1 1 2 3 4 9\n";
  const TetMesh t = read_tetgen(dir / "t");
  EXPECT_EQ(t.tets.row(0), Eigen::RowVector4i(0, 1, 2, 3));
  EXPECT_EQ(t.nodes(3, 2), 1.0);
}

TEST(MeshIo, SurfacesGoThroughOpenMesh) {
  const auto dir = test::scratch_dir("mesh_io_surface");
  const TetMesh m = small_mesh(1);
  const Surface s = boundary_surface(m);
  for (const char* ext : {".obj", ".ply", ".off"}) {
    const auto file = dir / (std::string("skin") + ext);
    write_surface(s, file);
    TriMesh back;
    ASSERT_TRUE(OpenMesh::IO::read_mesh(back, file.string())) << ext;
    EXPECT_EQ(back.n_vertices(), s.mesh.n_vertices()) << ext;
    EXPECT_EQ(back.n_faces(), s.mesh.n_faces()) << ext;
  }
  EXPECT_THROW(write_surface(s, dir / "skin.unknown"), std::runtime_error);
}

TEST(MeshIo, BadFilesNameTheFile) {
  const auto dir = test::scratch_dir("mesh_io_bad");
  std::ofstream(dir / "short.node") << "4 3 0 0\n0 0 0 0\n";
  std::ofstream(dir / "short.ele") << "0 4 0\n";
  EXPECT_THAT([&] { read_tetgen(dir / "short"); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("short.node")));
}

}  // namespace
}  // namespace beatsim::mesh
