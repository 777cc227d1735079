# Reference solutions from CalculiX (an external solver; no code of fem/): deck writer, runner with
# a cache keyed by the deck's hash, .dat reader, shipped results in assets/reference.
beatsim_module(reference
  SOURCES problem.cpp half_disc_mesh.cpp deck.cpp calculix.cpp reference.cpp full_disc.cpp points.cpp
  PUBLIC_DEPS beatsim::mesh Eigen3::Eigen)
