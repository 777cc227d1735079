# GoogleTest suites, one executable per module and label, registered with CTest.
# Labels: unit (fast, also run under ASan+UBSan), integration (several modules or the CLI),
# slow (long studies). Tests that need ../shared/data skip loudly when it is absent.
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

add_library(beatsim_test_support INTERFACE)
target_include_directories(beatsim_test_support INTERFACE "${PROJECT_SOURCE_DIR}")
target_compile_definitions(beatsim_test_support INTERFACE
  BEATSIM_DATA_DIR="${BEATSIM_DATA_DIR}" BEATSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BEATSIM_EXE="$<TARGET_FILE:beatsim>")
target_link_libraries(beatsim_test_support INTERFACE GTest::gtest GTest::gmock GTest::gtest_main)

# beatsim_test(NAME name LABEL unit|integration|slow SOURCES ... DEPS ... [TIMEOUT s])
function(beatsim_test)
  cmake_parse_arguments(ARG "" "NAME;LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE beatsim_test_support ${ARG_DEPS})
  beatsim_flags(${ARG_NAME})
  if(ARG_LABEL STREQUAL "integration")
    add_dependencies(${ARG_NAME} beatsim)
  endif()
  if(ARG_LABEL STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY BEATSIM_UNIT_TESTS ${ARG_NAME})
  endif()
  gtest_discover_tests(${ARG_NAME}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS "${ARG_LABEL}" TIMEOUT ${ARG_TIMEOUT}
               SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
               ENVIRONMENT "BEATSIM_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endfunction()

# beatsim_benchmark(NAME name SOURCES ... DEPS ...): Google Benchmark executables, not run by CTest
# (they print figures; see README "Benchmarks").
function(beatsim_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(${ARG_NAME} PRIVATE benchmark::benchmark ${ARG_DEPS})
  target_compile_definitions(${ARG_NAME} PRIVATE BEATSIM_DATA_DIR="${BEATSIM_DATA_DIR}")
  beatsim_flags(${ARG_NAME})
endfunction()

foreach(dir support mesh fem vision vision/twin motion haptic session igtl sweep render apps reference bench fuzz)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    if(dir STREQUAL "render" AND NOT BEATSIM_WITH_VTK)
      continue()
    endif()
    add_subdirectory(${dir})
  endif()
endforeach()

# The fast tests alone, for the sanitizer build (CMakePresets.json "asan").
get_property(unit_tests GLOBAL PROPERTY BEATSIM_UNIT_TESTS)
add_custom_target(beatsim_unit_tests DEPENDS ${unit_tests})

# The runtime and session tests, for the ThreadSanitizer build (CMakePresets.json "tsan" lists
# them in BEATSIM_TSAN_TESTS; .ci/tsan runs them).
if(BEATSIM_TSAN_TESTS)
  add_custom_target(beatsim_tsan_tests DEPENDS ${BEATSIM_TSAN_TESTS})
endif()
