// The frames the background has for the bus (background only), in front of the CAN controller's
// transmit FIFO (3 entries on an STM32G4's FDCAN): at most kFrames per tick. A tick with more
// (several replies at once) drops replies (parameter acks, scope frames), the latest first: the
// urgent frames (the emergency, the state and the heartbeat) always go out. Every frame dropped
// is counted, saturated at what the heartbeat carries.
#pragma once

#include <cstdint>

#include "flex/protocol/codec.hpp"

namespace flex::fw {

class TxQueue {
 public:
  static constexpr int kFrames = 6;

  explicit TxQueue(int joint = 1) : joint_(joint) {}
  // The slot for a frame with identifier id (a reply pushed out for an urgent frame), or nullptr:
  // the frame is lost (counted). Fill it in place.
  protocol::CanFrame* slot(std::uint32_t id);
  void push(const protocol::CanFrame& f) {
    if (protocol::CanFrame* s = slot(f.id)) *s = f;
  }
  void count_dropped(std::uint32_t frames);  // frames lost elsewhere (a full receive ring, a full event queue)

  int size() const { return count_; }
  const protocol::CanFrame& at(int k) const { return frames_[k]; }
  void clear() { count_ = 0; }  // the tick's frames have gone to the controller
  std::uint32_t dropped() const { return dropped_; }

 private:
  bool urgent(std::uint32_t id) const;
  protocol::CanFrame frames_[kFrames] = {};
  int count_ = 0;
  int joint_ = 1;
  std::uint32_t dropped_ = 0;
};

}  // namespace flex::fw
