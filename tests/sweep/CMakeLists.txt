# The sweep library; a sweep under mpirun -np 2 against the serial run (a demo study of our own).
beatsim_test(NAME sweep_unit_tests LABEL unit
  SOURCES sweep_test.cpp
  DEPS beatsim::sweep)
add_executable(sweep_demo sweep_demo.cpp)
target_link_libraries(sweep_demo PRIVATE beatsim::sweep)
beatsim_flags(sweep_demo)
beatsim_test(NAME sweep_mpi_tests LABEL integration
  SOURCES mpi_sweep_test.cpp
  DEPS beatsim::sweep)
target_compile_definitions(sweep_mpi_tests PRIVATE SWEEP_DEMO="$<TARGET_FILE:sweep_demo>")
add_dependencies(sweep_mpi_tests sweep_demo)
