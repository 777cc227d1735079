beatsim_module(fem
  SOURCES roark.cpp element.cpp stiffness.cpp constraints.cpp model.cpp
  PUBLIC_DEPS beatsim::mesh Eigen3::Eigen
  PRIVATE_DEPS CHOLMOD::CHOLMOD)
