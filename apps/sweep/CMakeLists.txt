# Parameter sweeps split over MPI ranks (Debian's Open MPI, which VTK already links); without MPI
# the same calls run serially.
beatsim_module(sweep
  SOURCES sweep.cpp
  PRIVATE_DEPS yaml-cpp)
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_link_libraries(beatsim_sweep PRIVATE MPI::MPI_C)
  target_compile_definitions(beatsim_sweep PRIVATE BEATSIM_WITH_MPI=1 OMPI_SKIP_MPICXX=1)
endif()
