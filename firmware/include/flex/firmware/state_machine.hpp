// The board's state machine and command watchdog (control interrupt): the state, the latched
// fault, the tick count, the watchdog's deadline (from the tick of the last valid command, decided
// here, so a stalled background still trips it) and the safe stop's start.
#pragma once

#include <cstdint>

#include "flex/firmware/torque_formats.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

struct StateMachine {
  protocol::JointState state = protocol::JointState::kBoot;
  protocol::FaultCode fault = protocol::FaultCode::kNone;
  std::uint32_t now = 0;                // ticks since create
  std::uint32_t watchdog_deadline = 0;  // enabled: a safe stop once now passes it
  std::uint32_t safe_stop_since = 0;
  TorqueQ u_received{}, u_applied{};    // the node's latest u (clamped), the u the loop tracks
  bool have_command = false;  // a u arrived since the last stop
  bool bumpless = false;      // the first enabled tick: u starts from the measured torque
  bool hold_from_tau = false;  // the first safe-stop tick: hold the measured torque

  void reset() { *this = StateMachine{}; }
  bool stopped() const { return state == protocol::JointState::kFault || state == protocol::JointState::kSafeStop; }
  void feed_watchdog(std::uint32_t ticks) { watchdog_deadline = now + ticks; }
  bool watchdog_expired() const { return static_cast<std::int32_t>(now - watchdog_deadline) > 0; }
  void enter_safe_stop(protocol::FaultCode why) {
    state = protocol::JointState::kSafeStop;
    fault = why;
    safe_stop_since = now;
    hold_from_tau = true;  // the torque to hold is the one the joint carries now
    have_command = false;  // the node's last u dies with the stop: after a reset only a new command moves the joint
  }
};

}  // namespace flex::fw
