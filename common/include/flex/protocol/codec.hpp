// Typed messages over the layouts, their encoders and decoders, alive-counter supervision and the
// two inboxes: what a joint board accepts and what the node accepts. Everything is pure (byte
// spans in, values out), heap-free and exception-free; a frame is either applied whole or rejected
// and counted.
#pragma once

#include <cstdint>

#include "flex/common/fixed.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::protocol {

using TorqueWire = fx::Fixed<kTorqueFrac>;      // Q9.6 on the wire (16 bits)
using ThetaWire = fx::Fixed<kThetaFrac>;        // Q3.20 (24 bits)
using ThetaDotWire = fx::Fixed<kThetaDotFrac>;  // Q8.15 (24 bits)

struct CommandMsg {
  std::uint8_t counter = 0;  // 8 bits on FD; the classic parts carry its low 4 bits
  Mode mode = Mode::kTorque;
  TorqueWire u[kMaxJoints] = {};
};
struct StateMsg {
  ThetaWire theta{};
  ThetaDotWire theta_dot{};
  TorqueWire tau{};
  JointState state = JointState::kBoot;
  FaultCode fault = FaultCode::kNone;
  std::uint8_t counter = 0;
};
struct ControlMsg {
  std::uint8_t target = 0;  // 0: every joint
  ControlCommand command = ControlCommand::kDisable;
  std::uint8_t counter = 0;
};
struct EmergencyMsg {
  FaultCode fault = FaultCode::kInternal;
  JointState state = JointState::kFault;
  std::uint8_t counter = 0;
};
struct ParamWriteMsg {
  std::uint8_t param = 0;  // a TorqueLoopField (flex/common/joint_params.hpp)
  ParamOp op = ParamOp::kStage;
  std::uint32_t value_bits = 0;  // IEEE-754 binary32, SI units
  std::uint8_t counter = 0;
};
struct ParamAckMsg {
  std::uint8_t param = 0;
  ParamOp op = ParamOp::kStage;
  std::uint8_t status = 0;  // AckStatus
  std::uint8_t counter = 0;
};
struct BoardQueryMsg {
  std::uint8_t target = 0;  // 0: every joint
  std::uint8_t page = 0;    // an InfoPage
  std::uint8_t counter = 0;  // echoed in the answer, not checked (kBoardQueryLayout)
};
struct BoardInfoMsg {
  std::uint8_t page = 0;
  bool known = false;  // false: no such page on this board (value 0)
  std::uint32_t value = 0;
  std::uint8_t counter = 0;  // the query's
};
struct BootCommandMsg {
  BootOp op = BootOp::kStatus;
  std::uint32_t value = 0;  // kBegin: the image's bytes; kEnd: its CRC-32P4
  std::uint8_t counter = 0;
};
struct BootStatusMsg {
  BootPhase phase = BootPhase::kIdle;
  std::uint8_t detail = 0;
  std::uint32_t received = 0;  // image bytes taken in order (24 bits)
  std::uint8_t counter = 0;
};
struct BootDataMsg {
  std::uint32_t offset = 0;  // of data[0] in the image (24 bits)
  std::uint8_t counter = 0;
  std::uint8_t data[kBootDataBytes] = {};  // past the image's end: 0xFF (erased flash)
};
struct BootDataClassicMsg {
  std::uint16_t index = 0;  // offset / kBootDataClassicBytes
  std::uint8_t data[kBootDataClassicBytes] = {};  // past the image's end: 0xFF (erased flash)
};
struct ScopeRequestMsg {
  ScopeOp op = ScopeOp::kArm;
  std::uint16_t ticks = 1;  // to capture (arm), 1 ... kScopeCapacity
  ScopeTrigger trigger = ScopeTrigger::kNow;
  std::uint8_t counter = 0;
};
struct ScopeStatusMsg {
  ScopePhase phase = ScopePhase::kIdle;
  std::uint16_t captured = 0;
  std::uint8_t counter = 0;
  std::int32_t previous_tau_raw = 0, tau_dot_raw = 0;  // the tau' estimator when the capture started
  bool has_previous = false;
};
struct ScopeRecord {
  std::int32_t tau_raw = 0, u_raw = 0, tau_m_raw = 0;  // TorqueQ (Q10.21) raw: the torque loop's inputs and output
};
struct ScopeDataMsg {
  std::uint16_t index = 0;  // of records[0] in the capture
  std::uint8_t counter = 0;
  ScopeRecord records[kScopeRecordsPerFrame];
};
struct HeartbeatMsg {
  std::uint8_t version_major = kVersionMajor, version_minor = kVersionMinor;
  JointState state = JointState::kBoot;  // the node's heartbeat uses kReady / kEnabled for its own state
  FaultCode fault = FaultCode::kNone;
  std::uint8_t counter = 0;
};

// Encoders. Fixed-point values wider than their wire format saturate to it.
CanFrame encode_command(const CommandMsg& m);
CanFrame encode_command_part(const CommandMsg& m, int group);  // classic: group 1, 2, 3
CanFrame encode_state(const StateMsg& m, int joint);
CanFrame encode_state_a(const StateMsg& m, int joint);
CanFrame encode_state_b(const StateMsg& m, int joint);
CanFrame encode_control(const ControlMsg& m);
CanFrame encode_emergency(const EmergencyMsg& m, int joint);
CanFrame encode_param_write(const ParamWriteMsg& m, int joint);
CanFrame encode_param_ack(const ParamAckMsg& m, int joint);
CanFrame encode_node_heartbeat(const HeartbeatMsg& m);
CanFrame encode_joint_heartbeat(const HeartbeatMsg& m, int joint);
CanFrame encode_scope_request(const ScopeRequestMsg& m, int joint);
CanFrame encode_board_query(const BoardQueryMsg& m);
CanFrame encode_board_info(const BoardInfoMsg& m, int joint);
CanFrame encode_boot_command(const BootCommandMsg& m, int joint);
CanFrame encode_boot_status(const BootStatusMsg& m, int joint);
CanFrame encode_boot_data(const BootDataMsg& m);
CanFrame encode_boot_data_classic(const BootDataClassicMsg& m);
CanFrame encode_scope_status(const ScopeStatusMsg& m, int joint);
CanFrame encode_scope_data(const ScopeDataMsg& m, int joint);
// The board's cyclic frames written in place (a transmit slot: no frame built and copied), the
// bytes past len left as they were.
void encode_state(const StateMsg& m, int joint, CanFrame& out);
void encode_state_a(const StateMsg& m, int joint, CanFrame& out);
void encode_state_b(const StateMsg& m, int joint, CanFrame& out);

// Decoders: kOk and m filled, or a rejection and m untouched. No counter check here.
DecodeStatus decode_command(const CanFrame& f, CommandMsg& m);
DecodeStatus decode_command_part(const CanFrame& f, int group, CommandMsg& m);  // fills u of its group
DecodeStatus decode_state(const CanFrame& f, int joint, StateMsg& m);
DecodeStatus decode_state_a(const CanFrame& f, int joint, StateMsg& m);  // theta, theta', counter
DecodeStatus decode_state_b(const CanFrame& f, int joint, StateMsg& m);  // tau, state, fault, counter
DecodeStatus decode_control(const CanFrame& f, ControlMsg& m);
DecodeStatus decode_emergency(const CanFrame& f, int joint, EmergencyMsg& m);
DecodeStatus decode_param_write(const CanFrame& f, int joint, ParamWriteMsg& m);
DecodeStatus decode_param_ack(const CanFrame& f, int joint, ParamAckMsg& m);
DecodeStatus decode_node_heartbeat(const CanFrame& f, HeartbeatMsg& m);
DecodeStatus decode_joint_heartbeat(const CanFrame& f, int joint, HeartbeatMsg& m);
DecodeStatus decode_scope_request(const CanFrame& f, int joint, ScopeRequestMsg& m);
DecodeStatus decode_board_query(const CanFrame& f, BoardQueryMsg& m);
DecodeStatus decode_board_info(const CanFrame& f, int joint, BoardInfoMsg& m);
DecodeStatus decode_boot_command(const CanFrame& f, int joint, BootCommandMsg& m);
DecodeStatus decode_boot_status(const CanFrame& f, int joint, BootStatusMsg& m);
DecodeStatus decode_boot_data(const CanFrame& f, BootDataMsg& m);
DecodeStatus decode_boot_data_classic(const CanFrame& f, BootDataClassicMsg& m);
DecodeStatus decode_scope_status(const CanFrame& f, int joint, ScopeStatusMsg& m);
DecodeStatus decode_scope_data(const CanFrame& f, int joint, ScopeDataMsg& m);

// The alive counter of one stream, after the AUTOSAR E2E profiles' counter check and state
// machine (E2E Profile 1/2 "SyncCounter", E2E_SM). With delta = counter - last accepted (mod 2^bits):
//   first frame (after construction or reset)   accepted: it synchronizes (INITIAL)
//   delta = 0                                    kCounterRepeated
//   1 <= delta <= max_gap + 1                    accepted (up to max_gap frames lost), also while
//                                                resynchronizing: the accepted stream resumed
//   behind: delta within the last quarter of     kCounterStale, nothing changes: a delayed,
//     the range (64 frames of 8-bit history)     out-of-order or replayed frame never feeds anyone
//   anything else: a jump                        kCounterSkipped; the jump starts a candidate
//                                                stream that is accepted only once sync_frames
//                                                further frames arrived in order (each within
//                                                max_gap + 1 of the one before, kCounterResync
//                                                until then): the sync_frames-th is the first accepted
// A frame is refused unless check() returns kOk. The history window keeps a restarted sender
// live: a stream that restarts further behind than the window is a jump, and one closer behind
// catches up within the window. An 8-bit counter cannot tell a replay of frames older than the
// window from a restarted sender: such a burst longer than sync_frames is accepted (the limit of
// any short alive counter; AUTOSAR's profiles share it).
class AliveCounter {
 public:
  constexpr AliveCounter(int bits = 8, int max_gap = 2, int sync_frames = 2)
      : modulus_(1u << bits), max_gap_(static_cast<std::uint32_t>(max_gap)), sync_frames_(static_cast<std::uint32_t>(sync_frames)) {}
  DecodeStatus check(std::uint32_t counter);
  void reset() {
    synced_ = false;
    resyncing_ = false;
  }
  bool synced() const { return synced_; }
  std::uint32_t last() const { return last_; }  // the last accepted counter (meaningful once synced)

 private:
  std::uint32_t distance(std::uint32_t from, std::uint32_t to) const { return (to + modulus_ - from) % modulus_; }
  bool in_window(std::uint32_t delta) const { return delta >= 1 && delta <= max_gap_ + 1; }
  std::uint32_t modulus_, max_gap_, sync_frames_;
  std::uint32_t last_ = 0, candidate_ = 0, run_ = 0;
  bool synced_ = false, resyncing_ = false;
};

// Every rejection by reason, and the accepted frames.
struct FrameCounts {
  std::uint32_t accepted = 0;
  std::uint32_t rejected[static_cast<int>(DecodeStatus::kCount)] = {};
  void add(DecodeStatus s) {
    if (s == DecodeStatus::kOk) {
      ++accepted;
    } else {
      ++rejected[static_cast<int>(s)];
    }
  }
  std::uint32_t total_rejected() const {
    std::uint32_t n = 0;
    for (const std::uint32_t r : rejected) n += r;
    return n;
  }
};

// What one joint board accepts: the command (FD, or its classic group), control frames for it or
// for all, its parameter writes, the node's heartbeat, board queries for it or for all (their
// counter not checked: kBoardQueryLayout). Each stream checks its own alive counter
// on every frame of it, whatever the frame's target: the control stream is one stream for every
// joint, so a control frame for another joint is checked and counted, then not delivered. Frames
// of streams this board does not follow are ignored (not counted: on a bus every board sees
// every frame).
class JointInbox {
 public:
  enum class Kind : std::uint8_t { kNone, kCommand, kControl, kParamWrite, kNodeHeartbeat, kScopeRequest, kBoardQuery, kBootCommand };
  struct Message {
    Kind kind = Kind::kNone;
    CommandMsg command;  // u of this joint in command.u[joint - 1]
    ControlMsg control;
    ParamWriteMsg param;
    HeartbeatMsg heartbeat;
    ScopeRequestMsg scope;
    BoardQueryMsg query;
    BootCommandMsg boot;
  };
  // max_gap: how many lost frames in a row a stream tolerates before the counter check rejects;
  // sync_frames: in-order frames after a jump before the stream is accepted again (AliveCounter).
  JointInbox(int joint, bool classic, int max_gap = 2, int sync_frames = 2);
  // Kind::kNone if the frame is not for this joint or was rejected (see counts()).
  Message receive(const CanFrame& f);
  // The same into m, in place: m.kind and the member of that kind written, the others left as they
  // were (the board's background keeps one Message rather than building and clearing one a frame).
  Kind receive(const CanFrame& f, Message& m);
  const FrameCounts& counts() const { return counts_; }
  void reset_counters();  // after a reset: every stream resynchronizes
  // The stream counters page (InfoPage::kStreamCounters): control, parameter and scope streams.
  std::uint32_t stream_counters() const;

 private:
  int joint_;
  bool classic_;
  AliveCounter command_, control_, param_, heartbeat_, scope_;
  FrameCounts counts_;
};

// What the node accepts from the joints: states (FD, or classic A + B with equal counters),
// emergencies, parameter acks, heartbeats, scope frames, board info (its counter the query's: not
// checked as a stream; the client matches it to its query).
class NodeInbox {
 public:
  enum class Kind : std::uint8_t { kNone, kState, kEmergency, kParamAck, kJointHeartbeat, kScopeStatus, kScopeData, kBoardInfo, kBootStatus };
  struct Message {
    Kind kind = Kind::kNone;
    int joint = 0;
    StateMsg state;
    EmergencyMsg emergency;
    ParamAckMsg ack;
    HeartbeatMsg heartbeat;
    ScopeStatusMsg scope_status;
    ScopeDataMsg scope_data;
    BoardInfoMsg info;
    BootStatusMsg boot;
  };
  NodeInbox(int joints, bool classic, int max_gap = 2, int sync_frames = 2);
  // A classic state is reported once both halves of the same counter arrived.
  Message receive(const CanFrame& f);
  const FrameCounts& counts() const { return counts_; }
  void reset_counters();

 private:
  struct Stream {
    AliveCounter state, emergency, ack, heartbeat, scope_status, scope_data;  // classic: state checks the B half (the pair's)
    StateMsg half;  // classic: the A half waiting for its B
    bool have_a = false;
  };
  int joints_;
  bool classic_;
  Stream streams_[kMaxJoints];
  FrameCounts counts_;
};

}  // namespace flex::protocol
