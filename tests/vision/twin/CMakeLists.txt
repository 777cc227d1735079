beatsim_test(NAME twin_unit_tests LABEL unit
  SOURCES camera_test.cpp renderer_test.cpp plate_test.cpp
  DEPS beatsim::twin beatsim::fem)
# The accuracy floors measured on the twin with vision's estimators, and the CLI.
beatsim_test(NAME twin_integration_tests LABEL integration
  SOURCES floors_itest.cpp cli_itest.cpp ssd_drift_itest.cpp
  DEPS beatsim::twin beatsim::vision)

# The twin includes no estimator and nothing of fem/ (vision/twin/CMakeLists.txt fails the build
# if it does); the same check as a test, and on a fixture that breaks the rule, so it can fail.
add_test(NAME twin_include_check
  COMMAND "${CMAKE_COMMAND}" "-DDIR=${PROJECT_SOURCE_DIR}/vision/twin" "-DALLOW=${BEATSIM_TWIN_ALLOWED_INCLUDES}"
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckIncludes.cmake")
add_test(NAME twin_include_check_fails
  COMMAND "${CMAKE_COMMAND}" "-DDIR=${CMAKE_CURRENT_SOURCE_DIR}/forbidden" "-DALLOW=${BEATSIM_TWIN_ALLOWED_INCLUDES}"
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckIncludes.cmake")
set_tests_properties(twin_include_check twin_include_check_fails PROPERTIES LABELS unit)
set_tests_properties(twin_include_check_fails PROPERTIES WILL_FAIL TRUE)
