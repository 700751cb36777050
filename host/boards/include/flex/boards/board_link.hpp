// The bus as the board client (board_client.hpp) sees it: send a frame, and the frames that
// arrive within a wait, with a clock. PortLink puts it on any CAN port that can wait for frames
// (SocketCAN); the tests put simulated boards behind it.
#pragma once

#include "flex/node/realtime.hpp"
#include "flex/protocol/can_frame.hpp"

namespace flex::boards {

class BoardLink {
 public:
  virtual ~BoardLink() = default;
  virtual bool send(const protocol::CanFrame& frame) = 0;  // false: not queued (the frame is lost)
  // Up to max frames that arrived, waiting at most timeout_s for the first; 0 when none came.
  virtual int receive(protocol::CanFrame* out, int max, double timeout_s) = 0;
  virtual double now_s() = 0;  // a monotonic clock, seconds
};

// A port with send, receive and wait_readable(timeout_s) (hal::socketcan::SocketCanPort).
template <typename Port>
class PortLink final : public BoardLink {
 public:
  explicit PortLink(Port& port) : port_(port) {}
  bool send(const protocol::CanFrame& frame) override { return port_.send(frame); }
  int receive(protocol::CanFrame* out, int max, double timeout_s) override {
    const int n = port_.receive(out, max);
    if (n > 0 || timeout_s <= 0.0 || !port_.wait_readable(timeout_s)) return n;
    return port_.receive(out, max);
  }
  double now_s() override { return node::monotonic_now_s(); }

 private:
  Port& port_;
};

}  // namespace flex::boards
