// The plant and the 7 joint boards (the firmware's JointApp) behind a real CAN port: what
// `flexctl virtual-robot` runs. The closed loop in external_node mode supplies the physics and the
// boards; this runs it against the port.
//   lockstep   each command frame received (the FD command, or the last classic part) advances
//              the robot by one node cycle of simulated time (ticks_per_cycle joint ticks; the
//              frames received before it reach the boards in the first tick): deterministic on a
//              slow or loaded machine; the boards' watchdogs count simulated time.
//   wall clock one joint tick per tick period on absolute deadlines (Pacer); the frames that
//              arrived by a tick reach the boards in it.
// It ends after duration_s of robot time, when the node disables the boards after they had been
// enabled (its session ended: all boards back in ready), after idle_timeout_s without a frame (lockstep), or on a signal.
#pragma once

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <string>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/closedloop/virtual_board_flash.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/node/realtime.hpp"

namespace flex::closedloop {

struct VirtualRobotOptions {
  double duration_s = 10.0;  // robot time
  bool lockstep = false;
  double idle_timeout_s = 5.0;
  // After the node disabled the boards, keep ticking on the wall clock this long (the boards'
  // scope uploads, which wait for a board that is not enabled).
  double linger_s = 0.0;
  node::RealtimeRequest realtime{};  // wall-clock mode only
  // The boards' flash and bootloaders (virtual_board_flash.hpp), given the frames of every tick;
  // an update runs in wall-clock mode (lockstep ticks only on the node's commands).
  VirtualBoardFlash* flash = nullptr;
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct VirtualRobotSummary {
  std::uint64_t cycles = 0, ticks = 0, deadline_misses = 0;
  std::uint64_t frames_sent = 0, frames_received = 0, frames_rejected = 0, send_failures = 0;
  std::uint64_t commands_received = 0;
  std::uint64_t irregular_cycles = 0;  // lockstep: a cycle whose frames were not one whole command
  std::uint64_t enabled_cycles = 0;
  double robot_time_s = 0.0;
  double tip_error_m = 0.0, max_tip_error_m = 0.0;  // link tip from its start, while enabled
  std::string ended_by;
  node::RealtimeResult realtime;
};

// Whether f completes a command: the FD command, or the last part of a classic one.
inline bool completes_command(const protocol::CanFrame& f, bool fd, int joints) {
  if (fd) return f.id == protocol::kCommandLayout.base_id;
  return f.id == protocol::kCommandPartLayout.base_id + static_cast<std::uint32_t>((joints + 2) / 3);
}

template <typename Port>
VirtualRobotSummary run_virtual_robot(const robot::Robot& robot, ClosedLoop& loop, Port& port, bool fd,
                                      const VirtualRobotOptions& options) {
  constexpr int kMaxFrames = 64;
  VirtualRobotSummary s;
  const int n = robot.model.n;
  model::Data data(robot.model);
  const Eigen::Vector3d tip0 = model::forward_kinematics(robot.model, data, loop.plant().state().q).translation();
  const auto total_cycles = static_cast<std::uint64_t>(std::llround(options.duration_s * robot.config.node_rate_hz));
  protocol::CanFrame rx[kMaxFrames], tx[kMaxFrames], pending[kMaxFrames];
  int pending_count = 0;
  bool was_enabled = false;
  const auto all_in = [&](protocol::JointState state) {
    for (int j = 1; j <= n; ++j) {
      if (loop.board(j).state() != state) return false;
    }
    return true;
  };
  const auto tick = [&](const protocol::CanFrame* frames, int count) {
    int sent = loop.external_tick(frames, count, tx, kMaxFrames);
    if (options.flash != nullptr) sent += options.flash->tick(loop, frames, count, tx + sent, kMaxFrames - sent);
    for (int i = 0; i < sent; ++i) {
      if (!port.send(tx[i])) ++s.send_failures;
    }
    ++s.ticks;
  };
  // After each node cycle of robot time: the tip, and whether the session ended.
  const auto end_of_cycle = [&]() -> bool {
    ++s.cycles;
    if (all_in(protocol::JointState::kEnabled)) {
      was_enabled = true;
      ++s.enabled_cycles;
      s.tip_error_m = (model::forward_kinematics(robot.model, data, loop.plant().state().q).translation() - tip0).norm();
      s.max_tip_error_m = std::max(s.max_tip_error_m, s.tip_error_m);
    } else if (was_enabled && all_in(protocol::JointState::kReady)) {
      s.ended_by = "disabled";
      return true;
    }
    if (s.cycles >= total_cycles) {
      s.ended_by = "duration";
      return true;
    }
    return false;
  };
  if (options.lockstep) {
    int commands_in_cycle = 0;
    for (bool done = false; !done;) {
      if (options.stop != nullptr && *options.stop) {
        s.ended_by = "signal";
        break;
      }
      if (!port.wait_readable(options.idle_timeout_s)) {
        if (options.stop != nullptr && *options.stop) continue;
        s.ended_by = "idle";
        break;
      }
      const int count = port.receive(rx, kMaxFrames);
      s.frames_received += static_cast<std::uint64_t>(count);
      for (int i = 0; i < count && !done; ++i) {
        if (pending_count < kMaxFrames) pending[pending_count++] = rx[i];
        if (rx[i].id >= protocol::kCommandPartLayout.base_id && rx[i].id <= protocol::kCommandLayout.base_id + 3) {
          ++commands_in_cycle;  // command frames (FD) or parts (classic) in this cycle
        }
        if (!completes_command(rx[i], fd, n)) continue;
        ++s.commands_received;
        if (commands_in_cycle != (fd ? 1 : (n + 2) / 3)) ++s.irregular_cycles;
        commands_in_cycle = 0;
        tick(pending, pending_count);
        pending_count = 0;
        for (int k = 1; k < loop.ticks_per_cycle(); ++k) tick(nullptr, 0);
        done = end_of_cycle();
      }
    }
  } else {
    s.realtime = node::enter_realtime(options.realtime);
    node::Pacer pacer(loop.tick_s());
    pacer.start();
    for (bool done = false; !done;) {
      if (options.stop != nullptr && *options.stop) {
        s.ended_by = "signal";
        break;
      }
      pacer.wait();
      const int count = port.receive(rx, kMaxFrames);
      s.frames_received += static_cast<std::uint64_t>(count);
      for (int i = 0; i < count; ++i) {
        if (completes_command(rx[i], fd, n)) ++s.commands_received;
      }
      tick(rx, count);
      if (s.ticks % static_cast<std::uint64_t>(loop.ticks_per_cycle()) == 0) done = end_of_cycle();
    }
    s.deadline_misses = pacer.deadline_misses();
  }
  if (s.ended_by == "disabled" && options.linger_s > 0.0) {
    node::Pacer pacer(loop.tick_s());
    pacer.start();
    const double until = node::monotonic_now_s() + options.linger_s;
    while (node::monotonic_now_s() < until && !(options.stop != nullptr && *options.stop)) {
      pacer.wait();
      const int count = port.receive(rx, kMaxFrames);
      s.frames_received += static_cast<std::uint64_t>(count);
      tick(rx, count);
    }
  }
  s.robot_time_s = loop.time_s();
  s.frames_sent = port.status().sent;
  for (int j = 1; j <= n; ++j) s.frames_rejected += loop.board(j).counts().total_rejected();
  return s;
}

}  // namespace flex::closedloop
