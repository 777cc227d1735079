beatsim_test(NAME haptic_unit_tests LABEL unit
  SOURCES collision_test.cpp rendering_test.cpp modes_test.cpp
  DEPS beatsim::haptic)
# Interposes malloc and operator new (allocation counting), so it is its own executable.
beatsim_test(NAME haptic_runtime_tests LABEL unit
  SOURCES servo_loop_test.cpp
  DEPS beatsim::haptic beatsim_allocation_counter)
