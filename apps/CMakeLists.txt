# One executable, `beatsim`; every apps/cmd_*.cpp adds one subcommand (apps/command.hpp).
file(GLOB BEATSIM_COMMANDS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/experiment*.cpp")
add_executable(beatsim main.cpp ${BEATSIM_COMMANDS})
target_include_directories(beatsim PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim PRIVATE beatsim::mesh beatsim::fem beatsim::vision beatsim::twin beatsim::haptic CLI11::CLI11)
if(BEATSIM_WITH_VTK)
  target_link_libraries(beatsim PRIVATE beatsim::render)
  target_compile_definitions(beatsim PRIVATE BEATSIM_WITH_VTK=1)
endif()
beatsim_flags(beatsim)
