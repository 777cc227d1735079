# The libraries beside the commands: the session runtime (apps/session/), the experiments
# (apps/experiments/), the CalculiX reference solutions (apps/reference/) and MPI sweeps
# (apps/sweep/); the commands below only parse and call them.
add_subdirectory(session)
add_subdirectory(experiments)
add_subdirectory(reference)
add_subdirectory(sweep)

# One executable, `beatsim`; every apps/cmd_*.cpp adds one subcommand (apps/command.hpp).
file(GLOB BEATSIM_COMMANDS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp")
add_executable(beatsim main.cpp ${BEATSIM_COMMANDS})
target_include_directories(beatsim PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim PRIVATE beatsim::mesh beatsim::fem beatsim::vision beatsim::twin beatsim::haptic
                                      beatsim::session beatsim::experiments beatsim::reference CLI11::CLI11)
if(BEATSIM_WITH_VTK)
  target_link_libraries(beatsim PRIVATE beatsim::render beatsim::session_view)
  target_compile_definitions(beatsim PRIVATE BEATSIM_WITH_VTK=1)
endif()
beatsim_flags(beatsim)
