beatsim_test(NAME apps_integration_tests LABEL integration
  SOURCES cli_itest.cpp)
beatsim_test(NAME main_job_tests LABEL integration TIMEOUT 900
  SOURCES experiments_itest.cpp)
