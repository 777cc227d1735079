# The session runtime: clocks, threads, frame sources, the vision and model stages, the servo
# stage's wiring, the per-tick log. beatsim::session depends on vision, fem and haptic only, so the
# sanitizer build (no VTK) builds and tests it; beatsim::session_view adds what draws or records
# VTK (the viewer's frame, the FEM volume series) and exists only with VTK.
beatsim_module(session
  SOURCES frame_source.cpp synthetic_stage.cpp fem_stage.cpp vision_stage.cpp stages.cpp devices.cpp platform.cpp tick_log.cpp workers.cpp session.cpp runner.cpp
  PUBLIC_DEPS beatsim::haptic beatsim::fem beatsim::vision beatsim::twin beatsim::mesh Threads::Threads)
if(BEATSIM_WITH_VTK)
  beatsim_module(session_view
    SOURCES view_frame.cpp volume_output.cpp live_view.cpp replay.cpp
    PUBLIC_DEPS beatsim::session beatsim::render)
endif()
