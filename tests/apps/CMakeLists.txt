beatsim_test(NAME apps_integration_tests LABEL integration
  SOURCES cli_test.cpp)
