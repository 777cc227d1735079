# haptic depends on fem for its LocalModel value only (DESIGN.md).
add_library(beatsim_haptic INTERFACE)
add_library(beatsim::haptic ALIAS beatsim_haptic)
target_include_directories(beatsim_haptic INTERFACE "${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim_haptic INTERFACE beatsim::fem Threads::Threads)
