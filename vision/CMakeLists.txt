# vision knows nothing of mesh or fem (DESIGN.md): plain Eigen/OpenCV values in and out.
file(GLOB BEATSIM_VISION_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cpp")
beatsim_module(vision
  SOURCES ${BEATSIM_VISION_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen ${OpenCV_LIBS})
add_subdirectory(twin)
