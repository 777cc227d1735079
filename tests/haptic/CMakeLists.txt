beatsim_test(NAME haptic_unit_tests LABEL unit
  SOURCES collision_test.cpp rendering_test.cpp
  DEPS beatsim::haptic)
