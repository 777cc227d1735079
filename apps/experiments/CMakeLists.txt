# beatsim::experiments: the paper's experiments, the main job and the comparison study, each
# set-up -> run -> report with file I/O at the edge; the commands in apps/ parse and call them.
file(GLOB BEATSIM_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
beatsim_module(experiments
  SOURCES ${BEATSIM_EXPERIMENTS_SOURCES}
  PUBLIC_DEPS beatsim::mesh beatsim::fem beatsim::vision beatsim::twin
              $<$<BOOL:${BEATSIM_WITH_VTK}>:beatsim::render>)
if(BEATSIM_WITH_VTK)
  target_compile_definitions(beatsim_experiments PRIVATE BEATSIM_WITH_VTK=1)
endif()
