# Render tests read files back with VTK's own readers, so they link VTK directly (tests only).
beatsim_test(NAME render_unit_tests LABEL unit
  SOURCES boundary_surface_test.cpp vtk_io_test.cpp
  DEPS beatsim::render ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS render_unit_tests MODULES ${VTK_LIBRARIES})
