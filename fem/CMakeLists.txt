beatsim_module(fem
  SOURCES roark.cpp roark_fit.cpp top_face_grid.cpp element.cpp stiffness.cpp constraints.cpp model.cpp sparse_forward.cpp condensation.cpp contact_condenser.cpp
    surface.cpp indenter.cpp vision_driven.cpp force_estimator.cpp study.cpp
    tracks.cpp estimation.cpp stress.cpp
  PUBLIC_DEPS beatsim::mesh Eigen3::Eigen
  PRIVATE_DEPS CHOLMOD::CHOLMOD)
