beatsim_test(NAME twin_unit_tests LABEL unit
  SOURCES twin_camera_test.cpp twin_render_test.cpp
  DEPS beatsim::vision)
# The accuracy floors of issue 4 measured on the twin with vision's estimators, and the CLI.
beatsim_test(NAME twin_integration_tests LABEL integration
  SOURCES twin_floors_itest.cpp twin_cli_itest.cpp
  DEPS beatsim::vision)
