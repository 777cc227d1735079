// tests/support/allocation_counter.hpp
// Counts every heap allocation the calling thread makes while an AllocationScope is alive, for
// the real-time tests (the servo loop must not allocate). Link the `beatsim_allocation_counter`
// object library into the test executable: it defines malloc, calloc, realloc, reallocarray,
// posix_memalign, aligned_alloc, memalign, valloc, pvalloc and free (forwarding to glibc's
// __libc_* functions) and every replaceable operator new/new[]/delete/delete[] (plain, sized,
// aligned, nothrow), so it sees allocations made by any library: libstdc++, Eigen
// (aligned_malloc -> malloc / posix_memalign), OpenCV (fastMalloc -> posix_memalign / malloc).
// Counters are thread_local, so other threads (a producer, the test harness) never add to them.
//
// Under AddressSanitizer or ThreadSanitizer the sanitizer runtime owns malloc and friends, so
// only the operator new/delete forms are counted there: full() is false and says why.
#pragma once

#include <cstdint>
#include <string>

namespace beatsim::test {

struct AllocationCounts {
  std::uint64_t malloc = 0;        // malloc
  std::uint64_t calloc = 0;        // calloc
  std::uint64_t realloc = 0;       // realloc, reallocarray
  std::uint64_t aligned = 0;       // posix_memalign, aligned_alloc, memalign, valloc, pvalloc
  std::uint64_t operator_new = 0;  // operator new / new[] in every form (counted once each)
  std::uint64_t free = 0;          // free of a non-null pointer, operator delete / delete[]
  std::uint64_t allocations() const { return malloc + calloc + realloc + aligned + operator_new; }
};

class AllocationScope {
 public:
  AllocationScope();  // arms counting on this thread, from zero
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  AllocationCounts counts() const;  // so far
};

// "malloc 1, calloc 0, ..." for a failure message.
inline std::string describe(const AllocationCounts& c) {
  return "malloc " + std::to_string(c.malloc) + ", calloc " + std::to_string(c.calloc) + ", realloc " +
         std::to_string(c.realloc) + ", aligned " + std::to_string(c.aligned) + ", operator new " +
         std::to_string(c.operator_new) + ", free/delete " + std::to_string(c.free);
}

// True when malloc and friends are interposed (not a sanitizer build).
bool allocation_counting_full();
// Why it is not, for a test's skip message; empty when full.
const char* allocation_counting_limit();

}  // namespace beatsim::test
