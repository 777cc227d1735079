// fem/contact_condenser.hpp
// The 30 Hz refresh of the haptic local model, cheap: K*_cc depends only on the contact node set
// (the factor is fixed), not on the state, the loads or the clamp motion, so it is cached by the
// set. A refresh with a set seen recently costs O(|c|^2) on top of the caller's solve; a new set
// costs its sparse compliance solves (fem::contact_stiffness). The cache keeps the most recently
// used sets (least recently used one evicted), so a stylus sliding back and forth hits it.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "fem/local_model.hpp"
#include "fem/model.hpp"

namespace beatsim::fem {

class ContactCondenser {
 public:
  // The model must outlive the condenser. capacity >= 1 sets (std::invalid_argument otherwise).
  explicit ContactCondenser(const FemModel& model, int capacity = 32);

  // Same result as make_local_model(model, state, contact, f, time) (fem/condensation.hpp), the
  // contact order included; throws like it. The set is keyed without its order.
  LocalModel local_model(const FemState& state, const std::vector<int>& contact,
                         const Eigen::VectorXd& f = {}, double time = 0);

  const FemModel& model() const { return model_; }
  std::uint64_t hits() const { return hits_; }
  std::uint64_t misses() const { return misses_; }

 private:
  struct Entry {
    int count = 0;
    std::array<int, LocalModel::kMaxNodes> nodes{};     // ascending
    LocalModel::Matrix K = LocalModel::Matrix::Zero();  // K*_cc in ascending node order
    std::uint64_t used = 0;
  };
  const FemModel& model_;
  std::vector<Entry> entries_;
  std::size_t capacity_;
  std::uint64_t clock_ = 0, hits_ = 0, misses_ = 0;
};

}  // namespace beatsim::fem
