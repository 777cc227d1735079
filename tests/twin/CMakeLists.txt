beatsim_test(NAME twin_unit_tests LABEL unit
  SOURCES twin_camera_test.cpp twin_render_test.cpp
  DEPS beatsim::vision)
