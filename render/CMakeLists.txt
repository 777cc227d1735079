# All VTK types stay inside render/ (STYLE.md).
add_library(beatsim_render INTERFACE)
add_library(beatsim::render ALIAS beatsim_render)
target_include_directories(beatsim_render INTERFACE "${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim_render INTERFACE beatsim::mesh)
