// The control interrupt's telemetry to the background: one writer (the control interrupt, the
// higher priority) that is never blocked, readers that retry when a write came between. The
// sequence number is odd while a write is in progress; a read is valid if the number was even
// and unchanged around the copy. T must be trivially copyable.
#pragma once

#include <atomic>
#include <cstdint>

namespace flex::fw {

template <typename T>
class Seqlock {
 public:
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "an interrupt must never wait for a lock");
  Seqlock() = default;
  // A copy of a board at rest (the host copies boards; never while either side runs).
  Seqlock(const Seqlock& o) { *this = o; }
  Seqlock& operator=(const Seqlock& o) {
    value_ = o.value_;
    sequence_.store(o.sequence_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    return *this;
  }

  void write(const T& value) {
    update([&](T& v) { v = value; });
  }
  // The writer changes the value in place (only the fields that change: the interrupt's budget).
  template <typename F>
  void update(F&& change) {
    const std::uint32_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);
    std::atomic_signal_fence(std::memory_order_seq_cst);  // the odd number before the data (one core: a compiler fence)
    change(value_);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    sequence_.store(s + 2, std::memory_order_relaxed);
  }

  // A consistent copy into out. On the board the writer preempts the reader and finishes before
  // the reader resumes, so the loop runs at most twice per write that lands inside it.
  void read(T& out) const {
    for (;;) {
      const std::uint32_t s = begin();
      out = value_;
      if (!changed_since(s)) return;
    }
  }
  T read() const {
    T copy;
    read(copy);
    return copy;
  }
  // The read in two halves, for a test that writes between them.
  std::uint32_t begin() const {
    std::uint32_t s = sequence_.load(std::memory_order_relaxed);
    while ((s & 1u) != 0) s = sequence_.load(std::memory_order_relaxed);  // only a second core could see this
    std::atomic_signal_fence(std::memory_order_seq_cst);  // the number before the data (one core: spsc_queue.hpp)
    return s;
  }
  const T& unchecked() const { return value_; }
  bool changed_since(std::uint32_t s) const {
    std::atomic_signal_fence(std::memory_order_seq_cst);
    return sequence_.load(std::memory_order_relaxed) != s;
  }

 private:
  T value_{};
  std::atomic<std::uint32_t> sequence_{0};
};

}  // namespace flex::fw
