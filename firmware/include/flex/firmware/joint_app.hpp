// The joint board's application around its torque loop: the state machine, the command watchdog,
// the safe reaction, limits, parameter sets applied atomically, and the board's side of the CAN
// protocol. Pure and tick-driven: one call per torque-loop tick with the frames received since the
// last one and the sensor readings; out come the motor torque, the brake and the frames to send.
// The HAL (hal/) feeds it on the target, the simulated bus and plant on the host.
//
// States (flex/protocol/messages.hpp), faults latch:
//   boot      motor off, brake on; a node heartbeat of the same major version -> ready
//             (another version -> fault, kVersionMismatch)
//   ready     motor off, brake on; commands are decoded (their u kept) but not applied;
//             parameter sets may be staged and committed; enable -> enabled
//   enabled   brake off, torque loop on the latest valid u (rate limited from the measured joint
//             torque at enable: bumpless); the watchdog, armed at enable, is fed
//             only by valid commands; timeout, bus-off, over-speed, a failed sensor -> safe stop
//             (kCommandTimeout every tick; every kCheckTicks = 4 ticks: kBusOff, kOverSpeed,
//             kEncoder: theta moved by more than 4 x the per-tick step limit, kTorqueSensor: tau
//             at full scale or the motor residual says tau is off by more than its limit: stuck,
//             offset); disable -> ready
//   safe stop brake on at once; the joint torque measured at the stop (what the spring carries,
//             mostly gravity: the best estimate the board has) is held through the torque loop
//             with local motor damping until the brake has engaged, then the motor is off -> fault
//             (holding the measured torque rather than the last u leaves no imbalance for the
//             brake to lock in)
//   fault     motor off, brake on; commands ignored (from the safe stop on: the stop forgets the
//             last u, so after the reset only a new command moves the joint); only a reset
//             (control frame) -> ready, every stream's alive counter resynchronizing
// A stop control frame (the node lost a joint or its law failed) is a safe stop from ready or
// enabled, fault kNodeRequest.
//
// Frames out: at most JointOutputs::kFrameSlots a tick. A tick with more (several replies at once)
// drops replies (parameter acks, scope frames), the latest first: the emergency, the state and the
// heartbeat always go out. Every frame dropped is counted (frames_dropped(), saturated at 65535)
// and the count travels in the heartbeat (flex/protocol/joint_heartbeat.hpp).
//
// Scope (CAN FD only): a scope request arms a capture of K ticks (K <= protocol::kScopeCapacity)
// that starts now, at the next enable, or at the next safe stop; each captured tick records the
// torque loop's inputs (tau, the u it tracked) and output (tau_m) as raw fixed point, and the
// tau' estimator's state at the start is kept, so that the capture can be recomputed bit for bit
// (flexctl replay-scope). The capture ends early when the loop stops. An upload request is
// answered with the status and then one data frame (4 ticks) per tick, only while the board is
// not enabled (refused with kRefusedEnabled otherwise: scope frames stay outside the cyclic
// schedule's bus budget).
#pragma once

#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/firmware/motor_residual.hpp"
#include "flex/firmware/torque_loop.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

using DampingQ = fx::Q<10, 21>;  // local motor damping, Nms/rad

struct JointAppConfig {
  int joint = 1;          // 1 ... protocol::kMaxJoints
  bool classic = false;   // classic CAN 2.0 frames instead of CAN FD
  TorqueLoopParams params{};  // the torque loop at boot (validated by JointApp::create)
  // Periods and timeouts in ticks of the torque loop.
  std::uint32_t state_period_ticks = 3;     // one state frame per node cycle (3 kHz / 1 kHz)
  std::uint32_t watchdog_ticks = 9;         // 3 ms: three node cycles at 1 kHz (issue: at most 5 ms)
  std::uint32_t brake_engage_ticks = 60;    // 20 ms: a spring-applied holding brake's engage time (estimate)
  std::uint32_t heartbeat_ticks = 300;      // 100 ms
  std::uint32_t state_phase_ticks = 0;      // the state goes out when ticks % state_period_ticks == this
  std::int32_t max_counter_gap = 2;         // frames a stream may lose in a row
  std::int32_t counter_sync_frames = 2;     // in-order frames after a counter jump before a stream is trusted again
  TorqueQ torque_limit_Nm = TorqueQ::from_raw(176 << 21);               // |u| clamp
  TorqueQ torque_step_limit_Nm = TorqueQ::from_raw(33 << 21);           // |u[k] - u[k-1]| per tick
  DampingQ safe_stop_damping_Nms_per_rad = DampingQ::from_raw(20 << 21);  // local damping in safe stop
  protocol::ThetaDotWire speed_limit_rad_per_s = protocol::ThetaDotWire::from_raw(4 << 15);
  // Sensor plausibility while enabled, each check off at 0: a failed sensor is a safe stop.
  TorqueQ torque_sensor_limit_Nm = TorqueQ::zero();                         // |tau| >= this: at full scale (saturated)
  protocol::ThetaWire encoder_step_limit_rad = protocol::ThetaWire::zero();  // |theta_k - theta_k-1| > this: a jump
  TorqueQ residual_limit_Nm = TorqueQ::zero();  // |r| of the motor residual (motor_residual.hpp) > this: tau is wrong
  double residual_bandwidth_rad_per_s = 50.0;   // K_O of that residual
};

struct JointInputs {
  protocol::ThetaWire theta{};         // motor position, link side (encoder)
  protocol::ThetaDotWire theta_dot{};  // its velocity estimate
  TorqueQ tau_Nm{};                    // joint torque sensor
  bool bus_off = false;                // the CAN controller is bus-off (it neither sends nor receives)
};

struct JointOutputs {
  static constexpr int kFrameSlots = 6;
  TorqueQ motor_torque_Nm{};
  bool brake = true;
  protocol::CanFrame frames[kFrameSlots];  // a tick's state, heartbeat, emergency, ack and scope frames
  int frame_count = 0;
};

class JointApp {
 public:
  static constexpr std::uint32_t kCheckTicks = 4;  // supervision period (a power of two)
  static_assert(kCheckTicks <= static_cast<std::uint32_t>(MotorResidual::kMaxTicks), "the residual's sum must not overflow");
  // Validates the config (joint number, torque-loop parameters); false leaves app untouched.
  static bool create(const JointAppConfig& config, JointApp& app);
  JointApp() = default;

  JointOutputs tick(const protocol::CanFrame* received, int count, const JointInputs& in);
  // The same into the caller's outputs, which the board keeps in static storage: the frames past
  // out.frame_count are left as they were (not cleared every tick).
  void tick(const protocol::CanFrame* received, int count, const JointInputs& in, JointOutputs& out);

  protocol::JointState state() const { return state_; }
  protocol::FaultCode fault() const { return fault_; }
  const protocol::FrameCounts& counts() const { return inbox_.counts(); }
  std::uint32_t now_ticks() const { return now_; }
  const TorqueLoopParams& params() const { return params_; }
  TorqueQ command_Nm() const { return u_applied_; }  // the u the torque loop tracks (or holds)
  protocol::ScopePhase scope_phase() const { return scope_phase_; }
  int scope_captured() const { return scope_count_; }
  std::uint32_t bus_off_count() const { return bus_off_count_; }  // bus-off events seen (rising edges)
  // Frames past a tick's output slots, saturated at protocol::kMaxFramesDropped; also in the heartbeat.
  std::uint32_t frames_dropped() const { return frames_dropped_; }
  TorqueQ motor_residual_Nm() const { return residual_.value(); }

 private:
  void handle(const protocol::JointInbox::Message& m, JointOutputs& out);
  void handle_param(const protocol::ParamWriteMsg& p, JointOutputs& out);
  void enter_safe_stop(protocol::FaultCode why, JointOutputs& out);
  void emit(const protocol::CanFrame& f, JointOutputs& out);
  // The slot this tick for a frame with identifier id (a reply pushed out for an urgent frame),
  // or -1: lost. Every frame lost is counted.
  int slot(std::uint32_t id, JointOutputs& out);
  TorqueQ limited_command(TorqueQ u);
  void handle_scope(const protocol::ScopeRequestMsg& r, JointOutputs& out);
  void emit_scope_status(protocol::ScopePhase phase, JointOutputs& out);
  // The torque loop's step with the scope around it: trigger, record.
  TorqueQ loop_step(TorqueQ u, TorqueQ tau, bool entering, JointOutputs& out);
  // The supervision of an enabled board: started at enable, checked every kDecimation ticks.
  void start_checks(const JointInputs& in);
  protocol::FaultCode window_checks(const JointInputs& in);

  JointAppConfig config_{};
  TorqueLoopParams params_{}, staged_{};
  bool staging_ = false;
  TorqueLoop loop_{};
  MotorResidual residual_{};
  protocol::ThetaWire window_theta_{};  // theta at the start of the sensor checks' window
  std::uint32_t window_start_ = 0;      // the tick of the last check (or of the enable)
  std::int64_t window_step_limit_ = 0;   // encoder_step_limit_rad over kCheckTicks
  bool was_bus_off_ = false;
  std::uint32_t bus_off_count_ = 0;
  std::uint32_t frames_dropped_ = 0;
  protocol::JointInbox inbox_{1, false};
  protocol::JointState state_ = protocol::JointState::kBoot;
  protocol::FaultCode fault_ = protocol::FaultCode::kNone;
  std::uint32_t now_ = 0, watchdog_deadline_ = 0, safe_stop_since_ = 0;
  TorqueQ u_received_{}, u_applied_{};
  bool have_command_ = false, bumpless_ = false, hold_from_tau_ = false;
  std::uint8_t state_counter_ = 0, emergency_counter_ = 0, ack_counter_ = 0, heartbeat_counter_ = 0;
  // Scope.
  protocol::ScopeRecord scope_[protocol::kScopeCapacity] = {};
  protocol::ScopePhase scope_phase_ = protocol::ScopePhase::kIdle;
  protocol::ScopeTrigger scope_trigger_ = protocol::ScopeTrigger::kNow;
  TauDotState scope_start_{};
  std::uint16_t scope_ticks_ = 0, scope_count_ = 0, upload_index_ = 0;
  std::uint8_t scope_status_counter_ = 0, scope_data_counter_ = 0;
};

}  // namespace flex::fw
