#include "flex/hal/socketcan/socketcan_port.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace flex::hal::socketcan {

namespace {

[[noreturn]] void fail(const std::string& interface, const std::string& what, int err) {
  throw std::runtime_error("SocketCAN " + interface + ": " + what + ": " + std::strerror(err));
}

}  // namespace

SocketCanPort::SocketCanPort(const std::string& interface, PortOptions options) : interface_(interface), options_(options) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    throw std::runtime_error("SocketCAN: interface name '" + interface + "' is empty or too long");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) fail(interface, "cannot open a raw CAN socket (is the can-raw module loaded?)", errno);
  try {
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) fail(interface, "no such interface", errno);
    const int index = ifr.ifr_ifindex;
    if (options_.fd) {
      if (::ioctl(fd_, SIOCGIFMTU, &ifr) < 0) fail(interface, "cannot read the mtu", errno);
      if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
        throw std::runtime_error("SocketCAN " + interface + ": not CAN FD capable (mtu " + std::to_string(ifr.ifr_mtu) +
                                 ", CAN FD needs " + std::to_string(CANFD_MTU) + "; for vcan: ip link set " + interface +
                                 " mtu 72)");
      }
      const int on = 1;
      if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) fail(interface, "CAN_RAW_FD_FRAMES", errno);
    }
    const can_err_mask_t errors = CAN_ERR_MASK;  // every error class: bus-off, passive, protocol ...
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) < 0) fail(interface, "CAN_RAW_ERR_FILTER", errno);
    const int on = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) fail(interface, "SO_TIMESTAMP", errno);
    if (options_.receive_buffer_bytes > 0 &&
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &options_.receive_buffer_bytes, sizeof options_.receive_buffer_bytes) < 0) {
      fail(interface, "SO_RCVBUF", errno);
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = index;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) fail(interface, "bind", errno);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCanPort::send(const protocol::CanFrame& f) {
  if (f.id > CAN_SFF_MASK || !protocol::valid_length(f.fd, f.len) || (f.fd && !options_.fd)) return false;
  ssize_t written;
  if (f.fd) {
    canfd_frame frame{};
    frame.can_id = f.id;
    frame.len = f.len;
    frame.flags = static_cast<__u8>(f.brs ? CANFD_BRS : 0);
    std::memcpy(frame.data, f.data, f.len);
    written = ::write(fd_, &frame, CANFD_MTU);
  } else {
    can_frame frame{};
    frame.can_id = f.id;
    frame.len = f.len;
    std::memcpy(frame.data, f.data, f.len);
    written = ::write(fd_, &frame, CAN_MTU);
  }
  if (written < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
      ++status_.send_would_block;
      return false;
    }
    fail(interface_, "write", errno);
  }
  ++status_.sent;
  return true;
}

void SocketCanPort::note_error_frame(std::uint32_t can_id, const std::uint8_t* data) {
  ++status_.error_frames;
  if (can_id & CAN_ERR_BUSOFF) {
    if (!status_.bus_off) ++status_.bus_off_events;
    status_.bus_off = true;
  }
  if (can_id & CAN_ERR_RESTARTED) {
    ++status_.restarts;
    status_.bus_off = false;
    status_.error_passive = false;
  }
  if (can_id & CAN_ERR_CRTL) {
    if (data[1] & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) ++status_.rx_overflows;
    if (data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) status_.error_passive = true;
    if (data[1] & CAN_ERR_CRTL_ACTIVE) status_.error_passive = false;
  }
}

bool SocketCanPort::read_one(TimedFrame& out) {
  for (;;) {
    canfd_frame frame{};
    iovec iov{&frame, sizeof frame};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return false;
      if (errno == EINTR) continue;
      fail(interface_, "recvmsg", errno);
    }
    if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) continue;  // not a CAN frame
    if (frame.can_id & CAN_ERR_FLAG) {
      note_error_frame(frame.can_id & CAN_ERR_MASK, frame.data);
      continue;
    }
    if (frame.can_id & (CAN_RTR_FLAG | CAN_EFF_FLAG)) continue;  // the protocol uses 11-bit data frames only
    out.frame = protocol::CanFrame{};
    out.frame.id = frame.can_id & CAN_SFF_MASK;
    out.frame.fd = n == static_cast<ssize_t>(CANFD_MTU);
    out.frame.brs = out.frame.fd && (frame.flags & CANFD_BRS);
    out.frame.len = static_cast<std::uint8_t>(std::min<int>(frame.len, out.frame.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN));
    std::memcpy(out.frame.data, frame.data, out.frame.len);
    out.timestamp_s = 0.0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
        timeval tv;
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        out.timestamp_s = static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
      }
    }
    ++status_.received;
    return true;
  }
}

int SocketCanPort::receive_timed(TimedFrame* out, int max) {
  int count = 0;
  while (count < max && read_one(out[count])) ++count;
  return count;
}

int SocketCanPort::receive(protocol::CanFrame* out, int max) {
  int count = 0;
  TimedFrame t;
  while (count < max && read_one(t)) out[count++] = t.frame;
  return count;
}

bool SocketCanPort::wait_readable(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0.0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1e3));
  for (;;) {
    const int r = ::poll(&p, 1, ms);
    if (r >= 0) return r > 0;
    if (errno != EINTR) fail(interface_, "poll", errno);
    return false;  // a signal: let the caller look at its stop flag
  }
}

}  // namespace flex::hal::socketcan
