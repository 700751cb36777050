// The control interrupt's work, one call per tick of the torque loop: the tick's sensor sample
// in; at most one request applied (a tick boundary); the latest command taken; the watchdog, the
// supervision and the safe reaction; the torque loop (17) with its limits and the scope's capture;
// the motor torque and the brake out; telemetry and events for the background. Fixed point only,
// no frame decoding, no loop over frames or parameters (firmware/README.md).
#pragma once

#include <cstdint>

#include "flex/firmware/board_channels.hpp"
#include "flex/firmware/joint_config.hpp"
#include "flex/firmware/scope_recorder.hpp"
#include "flex/firmware/state_machine.hpp"
#include "flex/firmware/supervisor.hpp"
#include "flex/firmware/torque_loop.hpp"

namespace flex::fw {

struct MotorOutputs {
  TorqueQ motor_torque_Nm{};
  bool brake = true;
};

class JointControl {
 public:
  void reset(const JointAppConfig& config, const TorqueLoopCoefficients& loop, const MotorResidualCoefficients& residual,
             const BoardLimits& limits);
  MotorOutputs tick(const JointInputs& in, BoardChannels& ch);
  // A board that reset after a fault (its watchdog, a processor fault) boots with it latched:
  // motor off, brake on, until the node resets it.
  void latch_boot_fault(protocol::FaultCode why) {
    machine_.state = protocol::JointState::kFault;
    machine_.fault = why;
  }

  const StateMachine& machine() const { return machine_; }
  const Supervisor& supervisor() const { return supervisor_; }
  const ScopeRecorder& scope() const { return scope_; }
  std::uint32_t requests_applied() const { return requests_applied_; }
  // Coefficients that arrived while the board was not accepting parameters (the background's
  // prediction says this never happens; counted, not applied, if it did).
  std::uint32_t coefficients_refused() const { return coefficients_refused_; }

 private:
  void apply(const ControlRequest& r, BoardChannels& ch);
  void take_command(BoardChannels& ch);
  void enter_safe_stop(protocol::FaultCode why, BoardChannels& ch);
  // The set's clamps and safe-stop damping (its sensor checks are the supervisor's).
  void take_limits(const BoardLimits& l) {
    torque_limit_Nm_ = l.torque_limit_Nm;
    torque_step_limit_Nm_ = l.torque_step_limit_Nm;
    safe_stop_damping_ = l.safe_stop_damping_Nms_per_rad;
  }
  TorqueQ loop_step(TorqueQ u, TorqueQ tau, bool entering, BoardChannels& ch);

  std::uint32_t watchdog_ticks_ = 0, brake_engage_ticks_ = 0;
  TorqueQ torque_limit_Nm_{}, torque_step_limit_Nm_{};  // the set's (BoardLimits)
  DampingQ safe_stop_damping_{};
  StateMachine machine_{};
  TorqueLoop loop_{};
  Supervisor supervisor_{};
  ScopeRecorder scope_{};
  std::uint32_t command_seen_ = 0, requests_applied_ = 0, coefficients_refused_ = 0;
};

}  // namespace flex::fw
