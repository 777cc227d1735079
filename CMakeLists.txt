# beatsim: vision-driven condensed FEM and multirate haptics for beating-heart surgery research.
cmake_minimum_required(VERSION 3.25)
# C is enabled on purpose: Debian's VTK 9.1 config asks for MPI::MPI_C.
project(beatsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BEATSIM_WERROR "Treat warnings in project code as errors" ON)
option(BEATSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BEATSIM_BUILD_TESTS "Build the GoogleTest suite and benchmarks" ON)
option(BEATSIM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; CMakePresets.json \"fuzz\")" OFF)
option(BEATSIM_WITH_VTK "Build the VTK render module (off only for sanitizer builds of the fast tests)" ON)
set(BEATSIM_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Third-party test data (stereo chessboards, endoscope video, ...); tests skip loudly without it")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(BeatsimTargets)

# Third-party packages, all from Debian's archive (.ci/install-deps).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d video videoio highgui)
find_package(OpenMesh REQUIRED)
find_package(Threads REQUIRED)
find_package(CHOLMOD REQUIRED)
find_package(TetGen REQUIRED)
if(BEATSIM_WITH_VTK)
  find_package(VTK 9 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonColor IOXML IOImage FiltersCore FiltersGeneral FiltersSources
    FiltersGeometry RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
    InteractionStyle ChartsCore ViewsContext2D RenderingContextOpenGL2 RenderingContext2D)
endif()

add_subdirectory(mesh)
add_subdirectory(fem)
add_subdirectory(vision)
add_subdirectory(haptic)
if(BEATSIM_WITH_VTK)
  add_subdirectory(render)
endif()
add_subdirectory(apps)

if(BEATSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(BEATSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
