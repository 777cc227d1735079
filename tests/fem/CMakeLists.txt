beatsim_test(NAME fem_unit_tests LABEL unit
  SOURCES roark_test.cpp roark_fit_test.cpp element_test.cpp condensation_test.cpp drivers_test.cpp
  DEPS beatsim::fem)
# Finer meshes: the regularised estimator against a finer truth mesh, the Roark validation.
beatsim_test(NAME fem_integration_tests LABEL integration
  SOURCES estimator_itest.cpp roark_fit_fem_itest.cpp cli_itest.cpp coarse_mesh_itest.cpp
  DEPS beatsim::fem beatsim::mesh)
beatsim_test(NAME fem_slow_tests LABEL slow TIMEOUT 1800
  SOURCES validation_itest.cpp
  DEPS beatsim::fem beatsim::mesh)
