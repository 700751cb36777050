// The joint board's application around its torque loop: the state machine, the command watchdog,
// the safe reaction, limits, parameter sets applied atomically, and the board's side of the CAN
// protocol, in three contexts (firmware/README.md): the control interrupt (JointControl), the CAN
// receive interrupt (receive(): a frame into the receive ring) and the background
// (JointBackground), which share only the BoardChannels. On a board each runs where it belongs;
// tick() runs them in the fixed order of one tick (receive, background, control, background),
// which is how the host (simulator, virtual robot, replays) runs the same code.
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
// Requests (enable, disable, stop, reset, new coefficients, scope arm and abort) take effect at
// the control interrupt's next tick boundary, one a tick, in the order the frames came.
//
// Frames out: at most JointOutputs::kFrameSlots a tick (TxQueue). A tick with more (several replies at once)
// drops replies (parameter acks, scope frames), the latest first: the emergency, the state and the
// heartbeat always go out. Every frame dropped, here or in a full receive ring, is counted
// (frames_dropped(), saturated at 65535) and the count travels in the heartbeat
// (flex/protocol/joint_heartbeat.hpp).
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
#include "flex/firmware/board_channels.hpp"
#include "flex/firmware/joint_background.hpp"
#include "flex/firmware/joint_config.hpp"
#include "flex/firmware/joint_control.hpp"
#include "flex/firmware/tx_queue.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

struct JointOutputs {
  static constexpr int kFrameSlots = TxQueue::kFrames;
  TorqueQ motor_torque_Nm{};
  bool brake = true;
  protocol::CanFrame frames[kFrameSlots];  // a tick's state, heartbeat, emergency, ack and scope frames
  int frame_count = 0;
};

class JointApp {
 public:
  static constexpr std::uint32_t kCheckTicks = Supervisor::kCheckTicks;
  // Validates the config (joint number, torque-loop parameters); false leaves app untouched.
  static bool create(const JointAppConfig& config, JointApp& app);
  // After create, on a board whose last reset came from a fault (kWatchdogReset, kHardFault): it
  // boots latched in that fault, reported in its state and heartbeat until the node resets it.
  void latch_boot_fault(protocol::FaultCode why) { control_.latch_boot_fault(why); }
  JointApp() = default;

  // The three contexts, for a board that runs each where it belongs.
  bool receive(const protocol::CanFrame& f);  // CAN receive interrupt (joint_app.cpp, compiled for speed)
  MotorOutputs control_tick(const JointInputs& in) { return control_.tick(in, channels_); }  // control interrupt
  void background_receive() { background_.receive(channels_); }  // background: the received frames
  void background_after_tick() { background_.after_tick(channels_, control_.scope()); }  // background: a tick's frames
  TxQueue& transmit_queue() { return background_.tx(); }

  // One tick in the fixed order: the frames received since the last tick, the background, the
  // control interrupt, the background's frames of the tick.
  JointOutputs tick(const protocol::CanFrame* received, int count, const JointInputs& in);
  // The same into the caller's outputs, which the board keeps in static storage: the frames past
  // out.frame_count are left as they were (not cleared every tick).
  void tick(const protocol::CanFrame* received, int count, const JointInputs& in, JointOutputs& out);

  int joint() const { return background_.joint(); }
  protocol::JointState state() const { return control_.machine().state; }
  protocol::FaultCode fault() const { return control_.machine().fault; }
  const protocol::FrameCounts& counts() const { return background_.counts(); }
  std::uint32_t now_ticks() const { return control_.machine().now; }
  const TorqueLoopParams& params() const { return background_.params(); }
  std::uint32_t config_crc() const { return background_.config_crc(); }  // of params(): params_record_crc
  // A firmware update's begin was taken (the motor off, the brake on): the platform resets into
  // its bootloader, which the update then continues with.
  bool bootloader_requested() const { return background_.bootloader_requested(); }
  const BoardIdentity& identity() const { return background_.identity(); }
  TorqueQ command_Nm() const { return control_.machine().u_applied; }  // the u the torque loop tracks (or holds)
  protocol::ScopePhase scope_phase() const {
    return background_.uploading() ? protocol::ScopePhase::kUploading : control_.scope().phase();
  }
  int scope_captured() const { return control_.scope().captured(); }
  std::uint32_t bus_off_count() const { return control_.supervisor().bus_off_count(); }  // bus-off events seen (rising edges)
  // Frames lost (past a tick's output slots, a full receive ring), saturated at
  // protocol::kMaxFramesDropped; also in the heartbeat.
  std::uint32_t frames_dropped() const { return background_.frames_dropped(); }
  TorqueQ motor_residual_Nm() const { return control_.supervisor().residual_Nm(); }
  const JointControl& control() const { return control_; }
  const JointBackground& background() const { return background_; }
  const BoardChannels& channels() const { return channels_; }

 private:
  BoardChannels channels_{};
  JointControl control_{};
  JointBackground background_{};
};

}  // namespace flex::fw
