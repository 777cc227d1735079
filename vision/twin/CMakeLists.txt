# The digital twin: the world (cameras, tissue, lighting, noise) and the source of ground truth.
# It may use mesh/ and vision's rig file type; it includes no estimator header (rectification,
# calibration, trackers, triangulation) and nothing of fem/, and the build fails if it does.
file(GLOB BEATSIM_TWIN_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
file(GLOB BEATSIM_TWIN_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.hpp")
beatsim_module(twin
  SOURCES ${BEATSIM_TWIN_SOURCES}
  PUBLIC_DEPS beatsim::vision Eigen3::Eigen ${OpenCV_LIBS})

set(BEATSIM_TWIN_ALLOWED_INCLUDES "^(vision/twin/[a-z_]+\\.hpp|vision/rig\\.hpp|vision/camera\\.hpp|mesh/.*)$"
    CACHE INTERNAL "Project headers the twin may include")
set(stamp "${CMAKE_CURRENT_BINARY_DIR}/twin_includes.ok")
add_custom_command(OUTPUT "${stamp}"
  COMMAND "${CMAKE_COMMAND}" "-DDIR=${CMAKE_CURRENT_SOURCE_DIR}" "-DALLOW=${BEATSIM_TWIN_ALLOWED_INCLUDES}"
          "-DWHAT=vision/twin" -P "${PROJECT_SOURCE_DIR}/cmake/CheckIncludes.cmake"
  COMMAND "${CMAKE_COMMAND}" -E touch "${stamp}"
  DEPENDS ${BEATSIM_TWIN_SOURCES} ${BEATSIM_TWIN_HEADERS} "${PROJECT_SOURCE_DIR}/cmake/CheckIncludes.cmake"
  COMMENT "Checking that vision/twin includes no estimator and nothing of fem/" VERBATIM)
add_custom_target(beatsim_twin_include_check DEPENDS "${stamp}")
add_dependencies(beatsim_twin beatsim_twin_include_check)
