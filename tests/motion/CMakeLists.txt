beatsim_test(NAME motion_unit_tests LABEL unit
  SOURCES motion_prediction_test.cpp predictors_test.cpp
  DEPS beatsim::vision beatsim::twin)
beatsim_test(NAME motion_integration_tests LABEL integration
  SOURCES recorded_heart_motion_itest.cpp
  DEPS beatsim::vision beatsim::twin)
