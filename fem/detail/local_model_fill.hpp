// fem/detail/local_model_fill.hpp (private)
// The parts of a LocalModel that come from the state (u_c0, f_c0, rest positions), shared by
// make_local_model and ContactCondenser; the stiffness is the caller's.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "fem/local_model.hpp"
#include "fem/model.hpp"

namespace beatsim::fem::detail {

// Throws std::invalid_argument for 0 or more than LocalModel::kMaxNodes nodes, a state of
// another model, or a force vector of the wrong size.
void check_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                       const Eigen::VectorXd& f);
void fill_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                      const Eigen::VectorXd& f, double time, LocalModel& lm);

}  // namespace beatsim::fem::detail
