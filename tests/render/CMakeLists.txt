# Render tests read files back with VTK's own readers, so they link VTK directly (tests only).
beatsim_test(NAME render_unit_tests LABEL unit
  SOURCES boundary_surface_test.cpp vtk_io_test.cpp interactive_stylus_test.cpp session_test.cpp
          volume_recorder_test.cpp
  DEPS beatsim::render ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS render_unit_tests MODULES ${VTK_LIBRARIES})
# Anything that opens a render window (off screen, under xvfb-run).
beatsim_test(NAME render_integration_tests LABEL integration
  SOURCES charts_test.cpp compare_charts_test.cpp viewer_test.cpp cli_render_test.cpp
  DEPS beatsim::render ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS render_integration_tests MODULES ${VTK_LIBRARIES})
