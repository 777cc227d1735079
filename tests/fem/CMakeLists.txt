beatsim_test(NAME fem_unit_tests LABEL unit
  SOURCES roark_test.cpp element_test.cpp
  DEPS beatsim::fem)
