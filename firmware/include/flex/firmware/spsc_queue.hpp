// A fixed-capacity queue between two of the board's contexts, one writer and one reader (the CAN
// receive interrupt and the background, the background and the control interrupt, ...). Lock
// free: the writer alone moves head, the reader alone moves tail, so either side may preempt the
// other anywhere. The contexts are interrupts of one core, which see memory in program order: a
// compiler fence orders the item against its index (no barrier instruction on the hot path); the
// host runs the contexts in one thread. A push into a full queue
// is refused and counted, never silent.
#pragma once

#include <atomic>
#include <cstdint>

namespace flex::fw {

template <typename T, std::uint32_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "a power of two: the indices run on and wrap by masking");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "an interrupt must never wait for a lock");

 public:
  static constexpr std::uint32_t kCapacity = N;

  SpscQueue() = default;
  // A copy of a board at rest (the host copies boards; never while either side runs).
  SpscQueue(const SpscQueue& o) { *this = o; }
  SpscQueue& operator=(const SpscQueue& o) {
    for (std::uint32_t i = 0; i < N; ++i) items_[i] = o.items_[i];
    head_.store(o.head_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    tail_.store(o.tail_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    overflows_.store(o.overflows_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    return *this;
  }

  // Writer. False when full: the item is not queued, and the overflow is counted (saturating).
  bool push(const T& item) {
    return push_with([&](T& slot) { slot = item; });
  }
  // The same, the writer filling the slot in place (write(T&)): a partial copy where the item's
  // unused tail need not move (a CAN frame's bytes past its length).
  template <typename Write>
  bool push_with(Write&& write) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_relaxed) >= N) {
      const std::uint32_t o = overflows_.load(std::memory_order_relaxed);
      if (o != UINT32_MAX) overflows_.store(o + 1, std::memory_order_relaxed);
      return false;
    }
    write(items_[head & (N - 1)]);
    std::atomic_signal_fence(std::memory_order_release);  // the item before its index
    head_.store(head + 1, std::memory_order_relaxed);
    return true;
  }
  bool full() const { return size() >= N; }

  // Reader: the oldest item in place (no copy), or nullptr when empty; pop() releases it.
  const T* front() const {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    std::atomic_signal_fence(std::memory_order_acquire);  // the index before the item
    return head == tail ? nullptr : &items_[tail & (N - 1)];
  }
  void pop() {
    std::atomic_signal_fence(std::memory_order_release);  // done with the item before the writer may reuse it
    tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  std::uint32_t size() const { return head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_relaxed); }
  std::uint32_t overflows() const { return overflows_.load(std::memory_order_relaxed); }
  // Only while neither side runs (at create).
  void clear() {
    head_.store(0, std::memory_order_relaxed);
    tail_.store(0, std::memory_order_relaxed);
    overflows_.store(0, std::memory_order_relaxed);
  }

 private:
  T items_[N] = {};
  std::atomic<std::uint32_t> head_{0}, tail_{0}, overflows_{0};
};

}  // namespace flex::fw
