// fem/detail/cholmod.hpp (private)
// FemModel's CHOLMOD state: the common, the supernodal factor of K_II, reusable solve workspaces
// and, built on first use, the supernodal elimination tree that the sparse right-hand-side
// forward solves walk (fem/sparse_forward.cpp). CHOLMOD's common is not thread safe, so solves
// on one model are serialised by the mutex (the 30 Hz loop has one solver thread).
#pragma once

#include <cholmod.h>

#include <mutex>
#include <vector>

#include "fem/model.hpp"

namespace beatsim::fem {

struct FemModel::Cholmod {
  cholmod_common common{};
  cholmod_factor* L = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
  std::mutex mutex;
  // Supernodal tree (empty until the first sparse solve): pinv[i] = position of free dof i in
  // the factor's order, col_super[k] = supernode holding column k, parent[s] = the supernode of
  // the first row below s's diagonal block (-1 at a root).
  std::vector<int> pinv, col_super, parent;

  Cholmod() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    common.print = 0;
    common.error_handler = nullptr;
    common.quick_return_if_not_posdef = 1;
  }
  ~Cholmod() {
    cholmod_free_dense(&X, &common);
    cholmod_free_dense(&Y, &common);
    cholmod_free_dense(&E, &common);
    cholmod_free_factor(&L, &common);
    cholmod_finish(&common);
  }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
};

}  // namespace beatsim::fem
