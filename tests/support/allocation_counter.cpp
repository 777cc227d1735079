// tests/support/allocation_counter.cpp: see allocation_counter.hpp.
// The allocation functions are defined in the test executable (this object library is linked into
// it), so the dynamic linker binds every library's calls to them; they forward to glibc's
// __libc_* entry points, which need no dlsym and so cannot recurse into themselves.
#include "tests/support/allocation_counter.hpp"

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define BEATSIM_ALLOC_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define BEATSIM_ALLOC_SANITIZED 1
#endif
#endif

namespace {
// Constant-initialised thread_local PODs: local-exec TLS in the executable, no allocation and no
// guard on first use, so reading them from inside malloc is safe.
thread_local bool t_armed = false;
thread_local beatsim::test::AllocationCounts t_counts;
thread_local int t_depth = 0;  // inside operator new: the malloc under it is not counted again

inline void count(std::uint64_t beatsim::test::AllocationCounts::*field) {
  if (t_armed && t_depth == 0) ++(t_counts.*field);
}
}  // namespace

namespace beatsim::test {

AllocationScope::AllocationScope() {
  t_counts = {};
  t_armed = true;
}
AllocationScope::~AllocationScope() { t_armed = false; }
AllocationCounts AllocationScope::counts() const { return t_counts; }

#ifdef BEATSIM_ALLOC_SANITIZED
bool allocation_counting_full() { return false; }
const char* allocation_counting_limit() {
  return "sanitizer build: the sanitizer owns malloc and friends, only operator new/delete are counted";
}
#else
bool allocation_counting_full() { return true; }
const char* allocation_counting_limit() { return ""; }
#endif

}  // namespace beatsim::test

using beatsim::test::AllocationCounts;

#ifndef BEATSIM_ALLOC_SANITIZED
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  count(&AllocationCounts::malloc);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count(&AllocationCounts::calloc);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count(&AllocationCounts::realloc);
  return __libc_realloc(p, n);
}
void* reallocarray(void* p, std::size_t n, std::size_t size) {
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  count(&AllocationCounts::realloc);
  return __libc_realloc(p, bytes);
}
void free(void* p) {
  if (p) count(&AllocationCounts::free);
  __libc_free(p);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0 || alignment == 0) return EINVAL;
  count(&AllocationCounts::aligned);
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count(&AllocationCounts::aligned);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count(&AllocationCounts::aligned);
  return __libc_memalign(alignment, n);
}
void* valloc(std::size_t n) {
  count(&AllocationCounts::aligned);
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  count(&AllocationCounts::aligned);
  return __libc_pvalloc(n);
}
}  // extern "C"
#endif

// Every replaceable operator new/delete, counted once as operator_new / free; the malloc or
// aligned_alloc under them is not counted a second time.
namespace {
void* counted_new(std::size_t n, std::size_t alignment, bool nothrow) {
  count(&AllocationCounts::operator_new);
  ++t_depth;
  void* p = alignment > __STDCPP_DEFAULT_NEW_ALIGNMENT__
                ? std::aligned_alloc(alignment, (n + alignment - 1) / alignment * alignment)
                : std::malloc(n ? n : 1);
  --t_depth;
  if (!p && !nothrow) throw std::bad_alloc();
  return p;
}
void counted_delete(void* p) {
  if (!p) return;
  count(&AllocationCounts::free);
  ++t_depth;
  std::free(p);
  --t_depth;
}
constexpr std::size_t kPlain = 0;
}  // namespace

// The replacements pair new with malloc and delete with free by design; GCC cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) { return counted_new(n, kPlain, false); }
void* operator new[](std::size_t n) { return counted_new(n, kPlain, false); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_new(n, kPlain, true); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_new(n, kPlain, true); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_new(n, static_cast<std::size_t>(a), false);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_new(n, static_cast<std::size_t>(a), false);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new(n, static_cast<std::size_t>(a), true);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new(n, static_cast<std::size_t>(a), true);
}
void operator delete(void* p) noexcept { counted_delete(p); }
void operator delete[](void* p) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_delete(p); }
