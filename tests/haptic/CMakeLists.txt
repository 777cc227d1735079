beatsim_test(NAME haptic_unit_tests LABEL unit
  SOURCES collision_test.cpp rendering_test.cpp modes_test.cpp
  DEPS beatsim::haptic)
# Replaces the global operator new (allocation counting), so it is its own executable.
beatsim_test(NAME haptic_runtime_tests LABEL unit
  SOURCES servo_loop_test.cpp
  DEPS beatsim::haptic)
# The session's fem and vision stages: local models against a full FEM re-solve, the dot tracker
# on the twin loop, a tracked session (meshes and renders: integration).
beatsim_test(NAME haptic_fem_tests LABEL integration
  SOURCES fem_stage_test.cpp
  DEPS beatsim::haptic beatsim::fem beatsim::mesh beatsim::vision beatsim::twin)
beatsim_test(NAME haptic_cli_tests LABEL integration
  SOURCES session_cli_test.cpp)
