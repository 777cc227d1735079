# Allocation counting for the real-time tests: an object library, so that its malloc family and
# operator new definitions land in the test executable itself (allocation_counter.hpp).
add_library(beatsim_allocation_counter OBJECT allocation_counter.cpp)
target_include_directories(beatsim_allocation_counter PUBLIC "${PROJECT_SOURCE_DIR}")
beatsim_flags(beatsim_allocation_counter)

beatsim_test(NAME allocation_counter_tests LABEL unit
  SOURCES allocation_counter_test.cpp
  DEPS beatsim_allocation_counter Eigen3::Eigen opencv_core)
