// haptic/spsc_ring.hpp
// A preallocated single-producer single-consumer ring: the servo loop pushes one record per tick
// (wait-free, drops and counts when full), a logger thread drains it to disk.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace beatsim::haptic {

template <typename T>
class SpscRing {
 public:
  // capacity: rounded up to a power of two.
  explicit SpscRing(std::size_t capacity) {
    std::size_t c = 1;
    while (c < capacity) c <<= 1;
    buffer_.resize(c);
    mask_ = c - 1;
  }
  bool push(const T& value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buffer_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer: calls fn(const T&) for every record available now; returns how many.
  template <typename Fn>
  std::size_t drain(Fn&& fn) {
    const std::size_t head = head_.load(std::memory_order_acquire);
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t n = head - tail;
    for (; tail != head; ++tail) fn(buffer_[tail & mask_]);
    tail_.store(tail, std::memory_order_release);
    return n;
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::size_t capacity() const { return buffer_.size(); }

 private:
  std::vector<T> buffer_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace beatsim::haptic
