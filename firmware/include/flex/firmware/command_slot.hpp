// The node's latest command, from the background (writer) to the control interrupt (reader), in
// two buffers and a sequence number: the writer fills the buffer the reader is not using and then
// publishes it by incrementing the sequence number; the reader takes the buffer of the number it
// read. The reader must have the higher priority (the control interrupt preempts the background,
// never the reverse): then a read never overlaps a write of the same buffer, and a torn command
// is impossible (tests/unit/test_board_channels.cpp preempts a write at every field).
#pragma once

#include <atomic>
#include <cstdint>

namespace flex::fw {

template <typename T>
class CommandSlot {
 public:
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "an interrupt must never wait for a lock");
  CommandSlot() = default;
  // A copy of a board at rest (the host copies boards; never while either side runs).
  CommandSlot(const CommandSlot& o) { *this = o; }
  CommandSlot& operator=(const CommandSlot& o) {
    buffers_[0] = o.buffers_[0];
    buffers_[1] = o.buffers_[1];
    sequence_.store(o.sequence_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    return *this;
  }

  // Writer: the buffer to fill, then publish().
  T& next() { return buffers_[(sequence_.load(std::memory_order_relaxed) + 1) & 1u]; }
  void publish() {
    std::atomic_signal_fence(std::memory_order_release);  // the buffer before its number (one core: spsc_queue.hpp)
    sequence_.store(sequence_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  // Reader: the sequence number of the latest command (0: none yet), and that command.
  std::uint32_t sequence() const {
    const std::uint32_t s = sequence_.load(std::memory_order_relaxed);
    std::atomic_signal_fence(std::memory_order_acquire);
    return s;
  }
  const T& at(std::uint32_t sequence) const { return buffers_[sequence & 1u]; }

  // Only while neither side runs (at create).
  void clear() {
    buffers_[0] = buffers_[1] = T{};
    sequence_.store(0, std::memory_order_relaxed);
  }

 private:
  T buffers_[2] = {};
  std::atomic<std::uint32_t> sequence_{0};
};

}  // namespace flex::fw
