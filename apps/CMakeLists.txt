# One executable, `beatsim`; every apps/cmd_*.cpp adds one subcommand (apps/command.hpp). Beside
# them the experiments library (apps/experiments/).
add_subdirectory(experiments)
file(GLOB BEATSIM_COMMANDS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp")
add_executable(beatsim main.cpp ${BEATSIM_COMMANDS})
target_include_directories(beatsim PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim PRIVATE beatsim::mesh beatsim::fem beatsim::vision beatsim::twin beatsim::haptic
                                      beatsim::experiments CLI11::CLI11)
if(BEATSIM_WITH_VTK)
  target_link_libraries(beatsim PRIVATE beatsim::render)
  target_compile_definitions(beatsim PRIVATE BEATSIM_WITH_VTK=1)
endif()
beatsim_flags(beatsim)
