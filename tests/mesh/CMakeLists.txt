beatsim_test(NAME mesh_unit_tests LABEL unit
  SOURCES scene_test.cpp
  DEPS beatsim::mesh)
