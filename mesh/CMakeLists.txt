beatsim_module(mesh
  SOURCES scene.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
target_compile_definitions(beatsim_mesh PRIVATE BEATSIM_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
