#include "fem/contact_condenser.hpp"

#include <algorithm>
#include <stdexcept>

#include "fem/condensation.hpp"
#include "fem/detail/local_model_fill.hpp"

namespace beatsim::fem {

ContactCondenser::ContactCondenser(const FemModel& model, int capacity) : model_(model) {
  if (capacity < 1) throw std::invalid_argument("contact condenser: capacity must be at least 1");
  capacity_ = static_cast<std::size_t>(capacity);
  entries_.reserve(capacity_);
}

LocalModel ContactCondenser::local_model(const FemState& state, const std::vector<int>& contact,
                                         const Eigen::VectorXd& f, double time) {
  detail::check_local_model(model_, state, contact, f);
  const int n = static_cast<int>(contact.size());
  // The key: the set in ascending order; order[k] = position of contact[k] in it.
  std::array<int, LocalModel::kMaxNodes> key{}, order{};
  std::copy(contact.begin(), contact.end(), key.begin());
  std::sort(key.begin(), key.begin() + n);
  if (std::adjacent_find(key.begin(), key.begin() + n) != key.begin() + n)
    throw std::invalid_argument("local model: a contact node is repeated");
  for (int k = 0; k < n; ++k)
    order[static_cast<std::size_t>(k)] = static_cast<int>(
        std::lower_bound(key.begin(), key.begin() + n, contact[static_cast<std::size_t>(k)]) - key.begin());

  Entry* hit = nullptr;
  for (Entry& e : entries_)
    if (e.count == n && std::equal(key.begin(), key.begin() + n, e.nodes.begin())) hit = &e;
  if (hit) {
    ++hits_;
  } else {
    ++misses_;
    const Eigen::MatrixXd K = contact_stiffness(model_, std::vector<int>(key.begin(), key.begin() + n));
    if (entries_.size() < capacity_) {
      hit = &entries_.emplace_back();
    } else {
      hit = &*std::min_element(entries_.begin(), entries_.end(),
                               [](const Entry& a, const Entry& b) { return a.used < b.used; });
    }
    hit->count = n;
    hit->nodes = key;
    hit->K.setZero();
    hit->K.topLeftCorner(3 * n, 3 * n) = K;
  }
  hit->used = ++clock_;

  LocalModel lm;
  for (int q = 0; q < n; ++q)
    for (int p = 0; p < n; ++p)
      lm.stiffness.block<3, 3>(3 * p, 3 * q) =
          hit->K.block<3, 3>(3 * order[static_cast<std::size_t>(p)], 3 * order[static_cast<std::size_t>(q)]);
  detail::fill_local_model(model_, state, contact, f, time, lm);
  return lm;
}

}  // namespace beatsim::fem
