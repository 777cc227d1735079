beatsim_test(NAME mesh_unit_tests LABEL unit
  SOURCES scene_test.cpp scene_keys_test.cpp tetgen_mesher_test.cpp membrane_test.cpp heart_patch_test.cpp surface_test.cpp
          io_test.cpp quadratic_test.cpp
  DEPS beatsim::mesh yaml-cpp)
# The CLI's .vtu output is read back through render (the one VTK XML reader and writer).
if(BEATSIM_WITH_VTK)
  beatsim_test(NAME mesh_integration_tests LABEL integration
    SOURCES mesh_cli_itest.cpp
    DEPS beatsim::mesh beatsim::render)
endif()
