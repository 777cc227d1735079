beatsim_module(mesh
  SOURCES scene.cpp tet_mesh.cpp quality.cpp tetgen_mesher.cpp detail/prism.cpp membrane.cpp heart_patch.cpp make_mesh.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp TetGen::TetGen)
target_compile_definitions(beatsim_mesh PRIVATE BEATSIM_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
