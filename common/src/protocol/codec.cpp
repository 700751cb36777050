#include "flex/protocol/codec.hpp"

#include "flex/protocol/fixed_layout.hpp"

namespace flex::protocol {

namespace {

std::int32_t clamp_raw(std::int32_t raw, const Signal& s) {
  return raw < s.min_raw ? s.min_raw : raw > s.max_raw ? s.max_raw : raw;
}

// A fixed-point value on a signal of the same fractional bits, saturated to the signal's width.
template <int F>
std::int32_t wire(fx::Fixed<F> v, const Signal& s) {
  return clamp_raw(v.raw(), s);
}


std::uint8_t u8of(std::int32_t v) { return static_cast<std::uint8_t>(v & 0xFF); }

bool finite_binary32(std::uint32_t bits) { return ((bits >> 23) & 0xFFu) != 0xFFu; }

}  // namespace

CanFrame encode_command(const CommandMsg& m) {
  std::int32_t raw[kMaxSignals] = {};
  raw[command::kCounter] = m.counter;
  raw[command::kMode] = static_cast<std::int32_t>(m.mode);
  for (int j = 0; j < kMaxJoints; ++j) raw[command::kU1 + j] = wire(m.u[j], kCommandLayout.signals[command::kU1 + j]);
  return encode_cyclic<kCommandLayout>(0, raw);
}

CanFrame encode_command_part(const CommandMsg& m, int group) {
  std::int32_t raw[kMaxSignals] = {};
  raw[command_part::kCounter] = m.counter & 0x0F;
  raw[command_part::kMode] = static_cast<std::int32_t>(m.mode);
  for (int k = 0; k < 3; ++k) {
    const int j = 3 * (group - 1) + k;
    raw[command_part::kUa + k] = j < kMaxJoints ? wire(m.u[j], kCommandPartLayout.signals[command_part::kUa + k]) : 0;
  }
  return encode_cyclic<kCommandPartLayout>(group, raw);
}

void encode_state(const StateMsg& m, int joint, CanFrame& out) {
  std::int32_t raw[kStateLayout.signal_count];
  raw[state::kTheta] = wire(m.theta, kStateLayout.signals[state::kTheta]);
  raw[state::kThetaDot] = wire(m.theta_dot, kStateLayout.signals[state::kThetaDot]);
  raw[state::kTau] = wire(m.tau, kStateLayout.signals[state::kTau]);
  raw[state::kState] = static_cast<std::int32_t>(m.state);
  raw[state::kFault] = static_cast<std::int32_t>(m.fault);
  raw[state::kCounter] = m.counter;
  encode_cyclic<kStateLayout>(joint, raw, out);
}

void encode_state_a(const StateMsg& m, int joint, CanFrame& out) {
  std::int32_t raw[kStateALayout.signal_count];
  raw[state_a::kTheta] = wire(m.theta, kStateALayout.signals[state_a::kTheta]);
  raw[state_a::kThetaDot] = wire(m.theta_dot, kStateALayout.signals[state_a::kThetaDot]);
  raw[state_a::kCounter] = m.counter;
  encode_cyclic<kStateALayout>(joint, raw, out);
}

void encode_state_b(const StateMsg& m, int joint, CanFrame& out) {
  std::int32_t raw[kStateBLayout.signal_count];
  raw[state_b::kTau] = wire(m.tau, kStateBLayout.signals[state_b::kTau]);
  raw[state_b::kState] = static_cast<std::int32_t>(m.state);
  raw[state_b::kFault] = static_cast<std::int32_t>(m.fault);
  raw[state_b::kCounter] = m.counter;
  encode_cyclic<kStateBLayout>(joint, raw, out);
}

CanFrame encode_state(const StateMsg& m, int joint) {
  CanFrame f;
  encode_state(m, joint, f);
  return f;
}

CanFrame encode_state_a(const StateMsg& m, int joint) {
  CanFrame f;
  encode_state_a(m, joint, f);
  return f;
}

CanFrame encode_state_b(const StateMsg& m, int joint) {
  CanFrame f;
  encode_state_b(m, joint, f);
  return f;
}

CanFrame encode_control(const ControlMsg& m) {
  const std::int32_t raw[kMaxSignals] = {m.target, static_cast<std::int32_t>(m.command), m.counter};
  return encode_cyclic<kControlLayout>(0, raw);
}

CanFrame encode_emergency(const EmergencyMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {static_cast<std::int32_t>(m.fault), static_cast<std::int32_t>(m.state), m.counter};
  return encode_cyclic<kEmergencyLayout>(joint, raw);
}

CanFrame encode_param_write(const ParamWriteMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {m.param & 0x3F, static_cast<std::int32_t>(m.op),
                                         static_cast<std::int32_t>(m.value_bits), m.counter};
  return encode_cyclic<kParamWriteLayout>(joint, raw);
}

CanFrame encode_param_ack(const ParamAckMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {m.param & 0x3F, static_cast<std::int32_t>(m.op), m.status, m.counter};
  return encode_cyclic<kParamAckLayout>(joint, raw);
}

CanFrame encode_scope_request(const ScopeRequestMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {static_cast<std::int32_t>(m.op), m.ticks, static_cast<std::int32_t>(m.trigger), m.counter};
  return encode_cyclic<kScopeRequestLayout>(joint, raw);
}

CanFrame encode_board_query(const BoardQueryMsg& m) {
  const std::int32_t raw[kMaxSignals] = {m.target, m.page & kMaxInfoPage, m.counter};
  return encode_cyclic<kBoardQueryLayout>(0, raw);
}

CanFrame encode_board_info(const BoardInfoMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {m.page & kMaxInfoPage, m.known ? 1 : 0, static_cast<std::int32_t>(m.value), m.counter};
  return encode_cyclic<kBoardInfoLayout>(joint, raw);
}

CanFrame encode_boot_command(const BootCommandMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {static_cast<std::int32_t>(m.op), static_cast<std::int32_t>(m.value), m.counter};
  return encode_cyclic<kBootCommandLayout>(joint, raw);
}

CanFrame encode_boot_status(const BootStatusMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {static_cast<std::int32_t>(m.phase), m.detail, static_cast<std::int32_t>(m.received & 0xFFFFFFu),
                                         m.counter};
  return encode_cyclic<kBootStatusLayout>(joint, raw);
}

CanFrame encode_boot_data(const BootDataMsg& m) {
  std::int32_t raw[kMaxSignals] = {static_cast<std::int32_t>(m.offset & 0xFFFFFFu), m.counter};
  for (int w = 0; w < kBootDataBytes / 4; ++w) raw[boot_data::kWord0 + w] = static_cast<std::int32_t>(load_le32(m.data + 4 * w));
  return encode_cyclic<kBootDataLayout>(0, raw);
}

CanFrame encode_boot_data_classic(const BootDataClassicMsg& m) {
  std::int32_t raw[kMaxSignals] = {m.index};
  for (int b = 0; b < kBootDataClassicBytes; ++b) raw[boot_data_classic::kByte0 + b] = m.data[b];
  return encode_cyclic<kBootDataClassicLayout>(0, raw);
}

CanFrame encode_scope_status(const ScopeStatusMsg& m, int joint) {
  const std::int32_t raw[kMaxSignals] = {static_cast<std::int32_t>(m.phase), m.captured, m.counter, m.previous_tau_raw,
                                         m.tau_dot_raw, m.has_previous ? 1 : 0};
  return encode_cyclic<kScopeStatusLayout>(joint, raw);
}

CanFrame encode_scope_data(const ScopeDataMsg& m, int joint) {
  std::int32_t raw[kMaxSignals] = {m.index, m.counter};
  for (int r = 0; r < kScopeRecordsPerFrame; ++r) {
    raw[scope_data::kRecord0 + 3 * r] = m.records[r].tau_raw;
    raw[scope_data::kRecord0 + 3 * r + 1] = m.records[r].u_raw;
    raw[scope_data::kRecord0 + 3 * r + 2] = m.records[r].tau_m_raw;
  }
  return encode_cyclic<kScopeDataLayout>(joint, raw);
}

CanFrame encode_node_heartbeat(const HeartbeatMsg& m) {
  const std::int32_t raw[kMaxSignals] = {m.version_major, m.version_minor, static_cast<std::int32_t>(m.state), m.counter};
  return encode_cyclic<kNodeHeartbeatLayout>(0, raw);
}

// encode_joint_heartbeat(m, joint): joint_heartbeat.cpp, with the board's health counts.

DecodeStatus decode_command(const CanFrame& f, CommandMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kCommandLayout>(0, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.counter = u8of(raw[command::kCounter]);
  m.mode = static_cast<Mode>(raw[command::kMode]);
  for (int j = 0; j < kMaxJoints; ++j) m.u[j] = TorqueWire::from_raw(raw[command::kU1 + j]);
  return s;
}

DecodeStatus decode_command_part(const CanFrame& f, int group, CommandMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kCommandPartLayout>(group, f, raw);
  if (s != DecodeStatus::kOk) return s;
  // The last group's unused slots must be zero (nothing is addressed to a joint that is not there).
  for (int k = 0; k < 3; ++k) {
    if (3 * (group - 1) + k >= kMaxJoints && raw[command_part::kUa + k] != 0) return DecodeStatus::kOutOfRange;
  }
  m.counter = u8of(raw[command_part::kCounter]);
  m.mode = static_cast<Mode>(raw[command_part::kMode]);
  for (int k = 0; k < 3; ++k) {
    const int j = 3 * (group - 1) + k;
    if (j < kMaxJoints) m.u[j] = TorqueWire::from_raw(raw[command_part::kUa + k]);
  }
  return s;
}

DecodeStatus decode_state(const CanFrame& f, int joint, StateMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kStateLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.theta = ThetaWire::from_raw(raw[state::kTheta]);
  m.theta_dot = ThetaDotWire::from_raw(raw[state::kThetaDot]);
  m.tau = TorqueWire::from_raw(raw[state::kTau]);
  m.state = static_cast<JointState>(raw[state::kState]);
  m.fault = static_cast<FaultCode>(raw[state::kFault]);
  m.counter = u8of(raw[state::kCounter]);
  return s;
}

DecodeStatus decode_state_a(const CanFrame& f, int joint, StateMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kStateALayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.theta = ThetaWire::from_raw(raw[state_a::kTheta]);
  m.theta_dot = ThetaDotWire::from_raw(raw[state_a::kThetaDot]);
  m.counter = u8of(raw[state_a::kCounter]);
  return s;
}

DecodeStatus decode_state_b(const CanFrame& f, int joint, StateMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kStateBLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.tau = TorqueWire::from_raw(raw[state_b::kTau]);
  m.state = static_cast<JointState>(raw[state_b::kState]);
  m.fault = static_cast<FaultCode>(raw[state_b::kFault]);
  m.counter = u8of(raw[state_b::kCounter]);
  return s;
}

DecodeStatus decode_control(const CanFrame& f, ControlMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kControlLayout>(0, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {u8of(raw[control::kTarget]), static_cast<ControlCommand>(raw[control::kCommand]), u8of(raw[control::kCounter])};
  return s;
}

DecodeStatus decode_emergency(const CanFrame& f, int joint, EmergencyMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kEmergencyLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {static_cast<FaultCode>(raw[emergency::kFault]), static_cast<JointState>(raw[emergency::kState]),
       u8of(raw[emergency::kCounter])};
  return s;
}

DecodeStatus decode_param_write(const CanFrame& f, int joint, ParamWriteMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kParamWriteLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  const auto bits = static_cast<std::uint32_t>(raw[param_write::kValue]);
  const auto op = static_cast<ParamOp>(raw[param_write::kOp]);
  if (op == ParamOp::kStage && !finite_binary32(bits)) return DecodeStatus::kNotFinite;
  m = {u8of(raw[param_write::kParam]), op, bits, u8of(raw[param_write::kCounter])};
  return s;
}

DecodeStatus decode_param_ack(const CanFrame& f, int joint, ParamAckMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kParamAckLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {u8of(raw[param_ack::kParam]), static_cast<ParamOp>(raw[param_ack::kOp]), u8of(raw[param_ack::kStatus]),
       u8of(raw[param_ack::kCounter])};
  return s;
}

DecodeStatus decode_scope_request(const CanFrame& f, int joint, ScopeRequestMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kScopeRequestLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {static_cast<ScopeOp>(raw[scope_request::kOp]), static_cast<std::uint16_t>(raw[scope_request::kTicks]),
       static_cast<ScopeTrigger>(raw[scope_request::kTrigger]), u8of(raw[scope_request::kCounter])};
  return s;
}

DecodeStatus decode_board_query(const CanFrame& f, BoardQueryMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kBoardQueryLayout>(0, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {u8of(raw[board_query::kTarget]), u8of(raw[board_query::kPage]), u8of(raw[board_query::kCounter])};
  return s;
}

DecodeStatus decode_board_info(const CanFrame& f, int joint, BoardInfoMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kBoardInfoLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  if (raw[board_info::kKnown] == 0 && raw[board_info::kValue] != 0) return DecodeStatus::kOutOfRange;  // an unknown page has no value
  m = {u8of(raw[board_info::kPage]), raw[board_info::kKnown] == 1, static_cast<std::uint32_t>(raw[board_info::kValue]),
       u8of(raw[board_info::kCounter])};
  return s;
}

DecodeStatus decode_boot_command(const CanFrame& f, int joint, BootCommandMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kBootCommandLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {static_cast<BootOp>(raw[boot_command::kOp]), static_cast<std::uint32_t>(raw[boot_command::kValue]), u8of(raw[boot_command::kCounter])};
  return s;
}

DecodeStatus decode_boot_status(const CanFrame& f, int joint, BootStatusMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kBootStatusLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {static_cast<BootPhase>(raw[boot_status::kPhase]), u8of(raw[boot_status::kDetail]), static_cast<std::uint32_t>(raw[boot_status::kReceived]),
       u8of(raw[boot_status::kCounter])};
  return s;
}

DecodeStatus decode_boot_data(const CanFrame& f, BootDataMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kBootDataLayout>(0, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.offset = static_cast<std::uint32_t>(raw[boot_data::kOffset]);
  m.counter = u8of(raw[boot_data::kCounter]);
  for (int w = 0; w < kBootDataBytes / 4; ++w) {
    const auto v = static_cast<std::uint32_t>(raw[boot_data::kWord0 + w]);
    for (int b = 0; b < 4; ++b) m.data[4 * w + b] = static_cast<std::uint8_t>(v >> (8 * b));
  }
  return s;
}

DecodeStatus decode_boot_data_classic(const CanFrame& f, BootDataClassicMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kBootDataClassicLayout>(0, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.index = static_cast<std::uint16_t>(raw[boot_data_classic::kIndex]);
  for (int b = 0; b < kBootDataClassicBytes; ++b) m.data[b] = u8of(raw[boot_data_classic::kByte0 + b]);
  return s;
}

DecodeStatus decode_scope_status(const CanFrame& f, int joint, ScopeStatusMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kScopeStatusLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {static_cast<ScopePhase>(raw[scope_status::kPhase]), static_cast<std::uint16_t>(raw[scope_status::kCaptured]),
       u8of(raw[scope_status::kCounter]), raw[scope_status::kPreviousTau], raw[scope_status::kTauDot],
       raw[scope_status::kHasPrevious] == 1};
  return s;
}

DecodeStatus decode_scope_data(const CanFrame& f, int joint, ScopeDataMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kScopeDataLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m.index = static_cast<std::uint16_t>(raw[scope_data::kIndex]);
  m.counter = u8of(raw[scope_data::kCounter]);
  for (int r = 0; r < kScopeRecordsPerFrame; ++r) {
    m.records[r] = {raw[scope_data::kRecord0 + 3 * r], raw[scope_data::kRecord0 + 3 * r + 1], raw[scope_data::kRecord0 + 3 * r + 2]};
  }
  return s;
}

DecodeStatus decode_node_heartbeat(const CanFrame& f, HeartbeatMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kNodeHeartbeatLayout>(0, f, raw);
  if (s != DecodeStatus::kOk) return s;
  if (raw[node_heartbeat::kNodeState] > static_cast<std::int32_t>(JointState::kFault)) return DecodeStatus::kOutOfRange;
  m.version_major = u8of(raw[node_heartbeat::kMajor]);
  m.version_minor = u8of(raw[node_heartbeat::kMinor]);
  m.state = static_cast<JointState>(raw[node_heartbeat::kNodeState]);
  m.fault = FaultCode::kNone;
  m.counter = u8of(raw[node_heartbeat::kCounter]);
  return s;
}

DecodeStatus decode_joint_heartbeat(const CanFrame& f, int joint, HeartbeatMsg& m) {
  std::int32_t raw[kMaxSignals];
  const DecodeStatus s = decode_fixed<kJointHeartbeatLayout>(joint, f, raw);
  if (s != DecodeStatus::kOk) return s;
  m = {u8of(raw[joint_heartbeat::kMajor]), u8of(raw[joint_heartbeat::kMinor]),
       static_cast<JointState>(raw[joint_heartbeat::kState]), static_cast<FaultCode>(raw[joint_heartbeat::kFault]),
       u8of(raw[joint_heartbeat::kCounter])};
  return s;
}

DecodeStatus AliveCounter::check(std::uint32_t counter) {
  counter %= modulus_;
  if (!synced_) {  // (never resynchronizing here: reset() clears that too)
    synced_ = true;
    last_ = counter;
    return DecodeStatus::kOk;
  }
  const std::uint32_t delta = distance(last_, counter);
  if (delta == 0) return DecodeStatus::kCounterRepeated;
  if (in_window(delta)) {  // the accepted stream goes on (a candidate, if any, was an intruder)
    last_ = counter;
    resyncing_ = false;
    return DecodeStatus::kOk;
  }
  if (resyncing_ && in_window(distance(candidate_, counter))) {
    candidate_ = counter;
    if (++run_ < sync_frames_) return DecodeStatus::kCounterResync;
    last_ = counter;  // sync_frames in order after the jump: the stream is trusted again
    resyncing_ = false;
    return DecodeStatus::kOk;
  }
  if (delta >= modulus_ - modulus_ / 4) return DecodeStatus::kCounterStale;  // history: never resynchronizes
  resyncing_ = true;  // a jump (or a second one): a new candidate, counted from here
  candidate_ = counter;
  run_ = 0;
  return DecodeStatus::kCounterSkipped;
}

JointInbox::JointInbox(int joint, bool classic, int max_gap, int sync_frames)
    : joint_(joint), classic_(classic), command_(classic ? 4 : 8, max_gap, sync_frames), control_(8, max_gap, sync_frames),
      param_(8, max_gap, sync_frames), heartbeat_(8, max_gap, sync_frames), scope_(8, max_gap, sync_frames) {}

void JointInbox::reset_counters() {
  command_.reset();
  control_.reset();
  param_.reset();
  heartbeat_.reset();
  scope_.reset();
}

std::uint32_t JointInbox::stream_counters() const {
  const AliveCounter* streams[] = {&control_, &param_, &scope_};
  std::uint32_t page = 0;
  for (std::uint32_t k = 0; k < 3; ++k) {
    if (!streams[k]->synced()) continue;
    page |= (streams[k]->last() & 0xFFu) << (8 * k);
    page |= 1u << (24 + k);
  }
  return page;
}

JointInbox::Kind JointInbox::receive(const CanFrame& f, Message& m) {
  DecodeStatus s = DecodeStatus::kUnknownId;
  AliveCounter* alive = nullptr;
  std::uint32_t counter = 0;
  Kind kind = Kind::kNone;
  const int group = (joint_ - 1) / 3 + 1;
  if (!classic_ && f.id == kCommandLayout.base_id) {
    s = decode_command(f, m.command);
    alive = &command_;
    counter = m.command.counter;
    kind = Kind::kCommand;
  } else if (classic_ && f.id == frame_id(kCommandPartLayout, group)) {
    s = decode_command_part(f, group, m.command);
    alive = &command_;
    counter = m.command.counter;
    kind = Kind::kCommand;
  } else if (f.id == kControlLayout.base_id) {
    s = decode_control(f, m.control);
    alive = &control_;
    counter = m.control.counter;
    kind = Kind::kControl;
  } else if (f.id == frame_id(kParamWriteLayout, joint_)) {
    s = decode_param_write(f, joint_, m.param);
    alive = &param_;
    counter = m.param.counter;
    kind = Kind::kParamWrite;
  } else if (f.id == kNodeHeartbeatLayout.base_id) {
    s = decode_node_heartbeat(f, m.heartbeat);
    alive = &heartbeat_;
    counter = m.heartbeat.counter;
    kind = Kind::kNodeHeartbeat;
  } else if (!classic_ && f.id == frame_id(kScopeRequestLayout, joint_)) {
    s = decode_scope_request(f, joint_, m.scope);
    alive = &scope_;
    counter = m.scope.counter;
    kind = Kind::kScopeRequest;
  } else if (f.id == kBoardQueryLayout.base_id) {
    s = decode_board_query(f, m.query);
    counts_.add(s);
    if (s != DecodeStatus::kOk || (m.query.target != 0 && m.query.target != joint_)) return m.kind = Kind::kNone;
    return m.kind = Kind::kBoardQuery;  // no stream: the counter is the client's tag (kBoardQueryLayout)
  } else if (f.id == frame_id(kBootCommandLayout, joint_)) {
    s = decode_boot_command(f, joint_, m.boot);
    counts_.add(s);
    return m.kind = s == DecodeStatus::kOk ? Kind::kBootCommand : Kind::kNone;  // checked by phase, as the bootloader does
  } else {
    return m.kind = Kind::kNone;  // not addressed to this board
  }
  // A rejected frame leaves its member as it was (the decoders' rule), and the counter read from it
  // is not checked.
  if (s == DecodeStatus::kOk) s = alive->check(counter);
  counts_.add(s);
  if (s != DecodeStatus::kOk) return m.kind = Kind::kNone;
  if (kind == Kind::kControl && m.control.target != 0 && m.control.target != joint_) return m.kind = Kind::kNone;  // checked, for another joint
  return m.kind = kind;
}

JointInbox::Message JointInbox::receive(const CanFrame& f) {
  Message m;
  receive(f, m);
  return m;
}

NodeInbox::NodeInbox(int joints, bool classic, int max_gap, int sync_frames) : joints_(joints), classic_(classic) {
  // Scope uploads may be cut (a retry starts over): their counters tolerate any gap.
  const AliveCounter cyclic(8, max_gap, sync_frames), upload(8, 255, sync_frames);
  for (auto& st : streams_) st = Stream{cyclic, cyclic, cyclic, cyclic, upload, upload, StateMsg{}, false};
}

void NodeInbox::reset_counters() {
  for (auto& st : streams_) {
    st.state.reset();
    st.emergency.reset();
    st.ack.reset();
    st.heartbeat.reset();
    st.scope_status.reset();
    st.scope_data.reset();
    st.have_a = false;
  }
}

NodeInbox::Message NodeInbox::receive(const CanFrame& f) {
  Message m;
  int joint = 0;
  const Layout* l = layout_for_id(f.id, joint);
  if (l == nullptr || l->direction != Direction::kJointToNode || joint < 1 || joint > joints_) {
    if (l == nullptr) counts_.add(DecodeStatus::kUnknownId);
    return {};  // the node's own frames (or a joint this robot does not have) are not for it
  }
  Stream& st = streams_[joint - 1];
  m.joint = joint;
  DecodeStatus s = DecodeStatus::kUnknownId;
  if (l == &kStateLayout && !classic_) {
    s = decode_state(f, joint, m.state);
    if (s == DecodeStatus::kOk) s = st.state.check(m.state.counter);
    m.kind = Kind::kState;
  } else if (l == &kStateALayout && classic_) {
    StateMsg half;
    s = decode_state_a(f, joint, half);
    if (s == DecodeStatus::kOk) {
      st.half = half;
      st.have_a = true;
    }
    counts_.add(s);
    return {};  // waits for its B half
  } else if (l == &kStateBLayout && classic_) {
    StateMsg b;
    s = decode_state_b(f, joint, b);
    if (s == DecodeStatus::kOk && (!st.have_a || st.half.counter != b.counter)) s = DecodeStatus::kCounterSkipped;
    if (s == DecodeStatus::kOk) s = st.state.check(b.counter);
    if (s == DecodeStatus::kOk) {
      m.state = st.half;
      m.state.tau = b.tau;
      m.state.state = b.state;
      m.state.fault = b.fault;
    }
    st.have_a = false;
    m.kind = Kind::kState;
  } else if (l == &kEmergencyLayout) {
    s = decode_emergency(f, joint, m.emergency);
    if (s == DecodeStatus::kOk) s = st.emergency.check(m.emergency.counter);
    m.kind = Kind::kEmergency;
  } else if (l == &kParamAckLayout) {
    s = decode_param_ack(f, joint, m.ack);
    if (s == DecodeStatus::kOk) s = st.ack.check(m.ack.counter);
    m.kind = Kind::kParamAck;
  } else if (l == &kJointHeartbeatLayout) {
    s = decode_joint_heartbeat(f, joint, m.heartbeat);
    if (s == DecodeStatus::kOk) s = st.heartbeat.check(m.heartbeat.counter);
    m.kind = Kind::kJointHeartbeat;
  } else if (l == &kScopeStatusLayout) {
    s = decode_scope_status(f, joint, m.scope_status);
    if (s == DecodeStatus::kOk) s = st.scope_status.check(m.scope_status.counter);
    m.kind = Kind::kScopeStatus;
  } else if (l == &kScopeDataLayout) {
    s = decode_scope_data(f, joint, m.scope_data);
    if (s == DecodeStatus::kOk) s = st.scope_data.check(m.scope_data.counter);
    m.kind = Kind::kScopeData;
  } else if (l == &kBoardInfoLayout) {
    s = decode_board_info(f, joint, m.info);
    m.kind = Kind::kBoardInfo;
  } else if (l == &kBootStatusLayout) {
    s = decode_boot_status(f, joint, m.boot);  // an answer, as board info: its counter not a stream (a board resets during an update)
    m.kind = Kind::kBootStatus;
  } else {
    s = DecodeStatus::kWrongLength;  // the other bus's variant of a state frame
  }
  counts_.add(s);
  if (s != DecodeStatus::kOk) return {};
  return m;
}

const Layout* layout_for_id(std::uint32_t id, int& joint) {
  for (const Layout* l : kAllLayouts) {
    const int n = instances(*l, kMaxJoints);
    for (int j = 1; j <= n; ++j) {
      if (frame_id(*l, j) == id) {
        joint = l->per_joint ? j : 0;
        return l;
      }
    }
  }
  joint = 0;
  return nullptr;
}

}  // namespace flex::protocol
