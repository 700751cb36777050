// Everything that crosses between the board's three contexts (firmware/README.md), each with one
// writer:
//   rx         CAN receive interrupt -> background   received frames (a ring; overflow counted)
//   requests   background -> control interrupt       state changes, new coefficients, scope arm/abort,
//                                                    applied in order, one per tick, at a tick boundary
//   command    background -> control interrupt       the node's latest u (double-buffered slot)
//   committed  background -> control interrupt       a committed parameter set, for its kCoefficients request
//   events     control interrupt -> background       what must become a frame: an emergency, a scope status
//   telemetry  control interrupt -> background       the latest tick's sample and state (seqlock)
#pragma once

#include <cstdint>

#include "flex/firmware/board_limits.hpp"
#include "flex/firmware/command_slot.hpp"
#include "flex/firmware/motor_residual.hpp"
#include "flex/firmware/seqlock.hpp"
#include "flex/firmware/spsc_queue.hpp"
#include "flex/firmware/torque_loop.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

struct JointInputs {
  protocol::ThetaWire theta{};         // motor position, link side (encoder)
  protocol::ThetaDotWire theta_dot{};  // its velocity estimate
  TorqueQ tau_Nm{};                    // joint torque sensor
  bool bus_off = false;                // the CAN controller is bus-off (it neither sends nor receives)
};

enum class RequestKind : std::uint8_t {
  kNodeAlive,        // a node heartbeat of our major version
  kVersionMismatch,  // a node heartbeat of another major version
  kEnable, kDisable, kStop, kReset,
  kCoefficients,     // a committed parameter set
  kScopeArm, kScopeAbort,
};

struct ControlRequest {
  RequestKind kind = RequestKind::kNodeAlive;  // kCoefficients: the set in BoardChannels::committed
  protocol::ScopeTrigger trigger = protocol::ScopeTrigger::kNow;  // kScopeArm
  std::uint16_t scope_ticks = 1;                                  // kScopeArm
};

// The state after a request, the same state where it does not apply: the one rule, used by the
// control interrupt (which applies requests) and the background (which predicts their effect on
// the frames that follow in the same pass).
constexpr protocol::JointState after_request(protocol::JointState s, RequestKind k) {
  using protocol::JointState;
  const bool stopped = s == JointState::kFault || s == JointState::kSafeStop;
  switch (k) {
    case RequestKind::kNodeAlive: return s == JointState::kBoot ? JointState::kReady : s;
    case RequestKind::kVersionMismatch: return stopped ? s : JointState::kSafeStop;
    case RequestKind::kEnable: return s == JointState::kReady ? JointState::kEnabled : s;
    case RequestKind::kDisable: return s == JointState::kEnabled ? JointState::kReady : s;
    case RequestKind::kStop: return s == JointState::kEnabled || s == JointState::kReady ? JointState::kSafeStop : s;
    case RequestKind::kReset: return s == JointState::kFault ? JointState::kReady : s;
    default: return s;
  }
}
// Parameter sets and their commit only while the motor is off and nothing is latched.
constexpr bool accepts_parameters(protocol::JointState s) {
  return s == protocol::JointState::kReady || s == protocol::JointState::kBoot;
}

// A committed parameter set in the control interrupt's formats. One slot, not in every queue entry:
// the background writes it before it posts the kCoefficients request, the control interrupt reads
// it when it applies that request, and the background writes no other set before that commit has
// settled (parameter frames wait meanwhile: JointBackground), so the writer never meets the reader.
struct CommittedSet {
  TorqueLoopCoefficients loop{};
  MotorResidualCoefficients residual{};
  BoardLimits limits{};
};

struct Command {
  TorqueQ u_Nm{};                   // already clamped to the board's |u| limit
  std::uint32_t after_requests = 0;  // requests posted before it: it takes effect only after them
};

struct ControlEvent {
  enum class Kind : std::uint8_t { kEmergency, kScopeStatus } kind = Kind::kEmergency;
  protocol::FaultCode fault = protocol::FaultCode::kNone;  // kEmergency, with the state
  protocol::JointState state = protocol::JointState::kBoot;
  protocol::ScopePhase phase = protocol::ScopePhase::kIdle;  // kScopeStatus: phase, count, start state
  std::uint16_t captured = 0;
  TauDotState start{};
};

struct Telemetry {
  std::uint32_t tick = 0;  // the control interrupt's tick count (0: none yet)
  JointInputs sample{};     // that tick's sensor sample
  protocol::JointState state = protocol::JointState::kBoot;
  protocol::FaultCode fault = protocol::FaultCode::kNone;
  std::uint32_t requests_applied = 0;  // requests taken from the queue so far
  std::uint32_t coefficients_refused = 0;  // committed sets the control interrupt refused (its state had changed)
  protocol::ScopePhase scope_phase = protocol::ScopePhase::kIdle;  // the capture's phase, count and start state
  std::uint16_t scope_captured = 0;
  TauDotState scope_start{};
};

struct BoardChannels {
  static constexpr std::uint32_t kRxFrames = 8;  // a tick's worst (board_io::kMaxFramesPerTick); the background drains it every tick
  static constexpr std::uint32_t kRequests = 4;  // a full queue holds frames back in the ring (backpressure), never loses one
  static constexpr std::uint32_t kEvents = 8;     // a tick's worst: an emergency and three scope statuses
  SpscQueue<protocol::CanFrame, kRxFrames> rx;
  SpscQueue<ControlRequest, kRequests> requests;
  CommittedSet committed{};  // the set of the kCoefficients request in the queue
  CommandSlot<Command> command;
  SpscQueue<ControlEvent, kEvents> events;
  Seqlock<Telemetry> telemetry;

  void clear() {
    rx.clear();
    requests.clear();
    committed = CommittedSet{};
    command.clear();
    events.clear();
    telemetry.write(Telemetry{});
  }
};

}  // namespace flex::fw
