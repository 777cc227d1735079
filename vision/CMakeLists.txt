# vision knows nothing of mesh or fem (DESIGN.md): plain Eigen/OpenCV values in and out.
add_library(beatsim_vision INTERFACE)
add_library(beatsim::vision ALIAS beatsim_vision)
target_include_directories(beatsim_vision INTERFACE "${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim_vision INTERFACE Eigen3::Eigen ${OpenCV_LIBS})
