beatsim_module(mesh
  SOURCES scene.cpp tet_mesh.cpp quality.cpp tetgen_mesher.cpp detail/prism.cpp membrane.cpp heart_patch.cpp make_mesh.cpp quadratic.cpp detail/extrude.cpp delaunay_2d.cpp surface.cpp io.cpp
  PUBLIC_DEPS Eigen3::Eigen OpenMeshCore
  PRIVATE_DEPS yaml-cpp TetGen::TetGen)
target_compile_definitions(beatsim_mesh PRIVATE BEATSIM_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
