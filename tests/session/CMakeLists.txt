# The session runtime (apps/session/). Suffixes: *_test.cpp unit, *_itest.cpp integration.
# The threads of a short real-time session on the synthetic stand-in.
beatsim_test(NAME session_unit_tests LABEL unit
  SOURCES runner_test.cpp
  DEPS beatsim::session)
# The fem and vision stages: local models against a full FEM re-solve, the dot tracker on the twin
# loop, a tracked session (meshes and renders: integration); the `session` command end to end.
beatsim_test(NAME session_integration_tests LABEL integration
  SOURCES fem_stage_itest.cpp session_cli_itest.cpp
  DEPS beatsim::session)
if(BEATSIM_WITH_VTK)
  # The view command's snapshot -> viewer wiring and the FEM volume output (--vtk) on a real FEM
  # stage and end to end.
  beatsim_test(NAME session_view_tests LABEL integration
    SOURCES view_frame_itest.cpp volume_output_itest.cpp
    DEPS beatsim::session_view ${VTK_LIBRARIES})
  target_compile_definitions(session_view_tests PRIVATE BEATSIM_WITH_VTK=1)
  vtk_module_autoinit(TARGETS session_view_tests MODULES ${VTK_LIBRARIES})
endif()
