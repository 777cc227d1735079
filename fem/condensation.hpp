// fem/condensation.hpp
// Static condensation (Guyan reduction) and compliance, always through CHOLMOD solves with the
// model's factor of K_II, never a dense inverse of K:
//   K*_SS = K_SS - K_SI K_II^-1 K_IS
// for a set S of constrained nodes (the other constrained nodes held fixed), and the compliance
// C_cc = (K_II^-1)_cc for a set c of free nodes. Both are 3|S| by 3|S|, node-major.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "fem/local_model.hpp"
#include "fem/model.hpp"

namespace beatsim::fem {

// K*_SS (N/mm) for nodes S, all of which must be constrained in the model (throws
// std::invalid_argument naming the first that is not). Cost: 3|S| sparse forward solves over
// the elimination-tree reach of each node's neighbours (FemModel::inverse_quadratic_form).
Eigen::MatrixXd condense(const FemModel& model, const std::vector<int>& nodes);

// C_cc (mm/N): displacement of the free nodes c under unit forces on c, the other constrained
// nodes held. Throws std::invalid_argument for a node that is constrained or out of range.
Eigen::MatrixXd compliance(const FemModel& model, const std::vector<int>& nodes);

// K*_cc = C_cc^-1 (N/mm) for free nodes c: the stiffness of the body seen from c with every other
// free dof relaxed and the constrained ones held. Depends on the node set only, not on the state
// (fem/contact_condenser.hpp caches it). Cost: 3|c| sparse forward solves along the elimination
// tree (a few ms on the default membrane).
Eigen::MatrixXd contact_stiffness(const FemModel& model, const std::vector<int>& contact);

// The Norton-equivalent local model for contact nodes c (free in the model, at most
// LocalModel::kMaxNodes): K*_cc = C_cc^-1 (the stiffness of the body seen from c with every other
// free dof relaxed and the constrained ones held), u_c0 from the state, f_c0 = the external force
// the solve applied on c (f, 3N, or zero when f is empty). Then for contact displacements u_c,
// f_c = K*_cc (u_c - u_c0) + f_c0 is the force that holds c there, exactly as a full re-solve with c
// prescribed would give (tests/fem/condensation_test.cpp).
LocalModel make_local_model(const FemModel& model, const FemState& state, const std::vector<int>& contact,
                            const Eigen::VectorXd& f = {}, double time = 0);

}  // namespace beatsim::fem
