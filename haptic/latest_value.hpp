// haptic/latest_value.hpp
// A wait-free single-producer single-consumer latest-value slot (triple buffer, as SOFA's
// LCPForceFeedback hands the haptic thread its data). The producer fills the back buffer and
// publishes it; the consumer takes the newest published buffer, never waits and never sees a torn
// value. Values that own heap memory (vectors) stay allocation-free on both sides once every buffer
// has been sized: publishing swaps indices, it never copies.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace beatsim::haptic {

template <typename T>
class LatestValue {
 public:
  LatestValue() = default;
  // Every buffer starts as a copy of `initial` (so vectors inside are presized).
  explicit LatestValue(const T& initial) : buffers_{initial, initial, initial} {}
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Producer side. The buffer to fill; it holds an older value (possibly stale by two versions).
  T& back() { return buffers_[back_]; }
  // Producer side: makes back() the newest value. Wait-free.
  void publish() {
    const std::uint32_t old = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = old & kIndex;
    ++published_;
  }
  void publish(const T& value) {
    back() = value;
    publish();
  }

  // Consumer side: true when a value newer than current() has been published.
  bool has_new() const { return (middle_.load(std::memory_order_acquire) & kFresh) != 0; }
  // Consumer side: the value taken last (default-constructed before the first take).
  const T& current() const { return buffers_[front_]; }
  // Consumer side: takes the newest value if there is one; returns true when it did. Wait-free.
  // References from current() are invalidated only by this call.
  bool take() {
    if (!has_new()) return false;
    const std::uint32_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    return true;
  }

  // Number of publish() calls (producer side counter; for statistics only).
  std::uint64_t published() const { return published_; }

 private:
  static constexpr std::uint32_t kFresh = 4;
  static constexpr std::uint32_t kIndex = 3;
  std::array<T, 3> buffers_{};
  std::uint32_t back_ = 0;                            // owned by the producer
  alignas(64) std::atomic<std::uint32_t> middle_{1};  // index | kFresh
  alignas(64) std::uint32_t front_ = 2;               // owned by the consumer
  std::uint64_t published_ = 0;
};

}  // namespace beatsim::haptic
