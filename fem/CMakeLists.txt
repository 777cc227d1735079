beatsim_module(fem
  SOURCES roark.cpp
  PUBLIC_DEPS beatsim::mesh Eigen3::Eigen
  PRIVATE_DEPS CHOLMOD::CHOLMOD)
