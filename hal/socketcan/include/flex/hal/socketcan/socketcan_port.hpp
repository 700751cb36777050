// A CAN port on Linux SocketCAN (hal::CanPort): a raw CAN socket bound to one interface, classic
// CAN 2.0 or CAN FD (CANFD_MTU frames; the interface must have mtu 72), non-blocking both ways,
// with the kernel's receive timestamp of every frame and the controller's error frames (bus-off,
// error passive, lost arbitration ...) counted and reported instead of being handed out as data.
// Frames this socket sent are not received back (the kernel's default for raw sockets).
#pragma once

#include <cstdint>
#include <string>

#include "flex/protocol/can_frame.hpp"

namespace flex::hal::socketcan {

struct PortOptions {
  bool fd = true;                // CAN FD frames (needs the interface's mtu 72); classic otherwise
  int receive_buffer_bytes = 0;  // SO_RCVBUF, 0: the kernel's default
};

// What the controller reported through error frames, and the port's own counts.
struct PortStatus {
  std::uint64_t sent = 0, received = 0;
  std::uint64_t send_would_block = 0;  // the kernel's queue was full: the frame was not sent
  std::uint64_t error_frames = 0;      // every error frame (bus-off, passive, protocol, ...)
  std::uint64_t bus_off_events = 0;
  std::uint64_t restarts = 0;          // the controller restarted after bus-off
  std::uint64_t rx_overflows = 0;      // controller rx overflow (CAN_ERR_CRTL_RX_OVERFLOW)
  bool bus_off = false;                // since the last bus-off, until a restart
  bool error_passive = false;
};

struct TimedFrame {
  protocol::CanFrame frame;
  double timestamp_s = 0.0;  // the kernel's receive time (CLOCK_REALTIME), 0 if it gave none
};

class SocketCanPort {
 public:
  // Opens and binds; throws std::runtime_error naming the interface and the cause (no such
  // interface, not CAN FD capable, no permission ...).
  SocketCanPort(const std::string& interface, PortOptions options = {});
  ~SocketCanPort();
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  // hal::CanPort. send: false if the frame cannot be queued now (or is not valid for this port).
  bool send(const protocol::CanFrame& frame);
  int receive(protocol::CanFrame* out, int max);
  // As receive, with the kernel timestamps.
  int receive_timed(TimedFrame* out, int max);
  // Waits until a frame can be read or timeout_s passed (poll); true if readable.
  bool wait_readable(double timeout_s);

  const PortStatus& status() const { return status_; }
  const std::string& interface() const { return interface_; }
  bool fd() const { return options_.fd; }
  int native_handle() const { return fd_; }

 private:
  bool read_one(TimedFrame& out);  // false: nothing to read (error frames are consumed)
  void note_error_frame(std::uint32_t can_id, const std::uint8_t* data);

  std::string interface_;
  PortOptions options_;
  int fd_ = -1;
  PortStatus status_;
};

}  // namespace flex::hal::socketcan
