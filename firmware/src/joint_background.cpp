#include "flex/firmware/joint_background.hpp"

#include <bit>

#include "flex/protocol/joint_heartbeat.hpp"

namespace flex::fw {

namespace {

using protocol::ControlCommand;
using protocol::JointState;
using protocol::ScopePhase;

// u from the wire (Q9.6) in the loop's format (Q10.21): exact, a shift.
TorqueQ from_wire(protocol::TorqueWire u) { return fx::convert<TorqueQ::kFracBits>(u); }

ControlRequest request(RequestKind kind) {
  ControlRequest r;
  r.kind = kind;
  return r;
}

}  // namespace

void JointBackground::reset(const JointAppConfig& config, TorqueQ torque_limit_Nm) {
  joint_ = config.joint;
  classic_ = config.classic;
  state_period_ticks_ = config.state_period_ticks;
  state_phase_ticks_ = config.state_phase_ticks % config.state_period_ticks;  // state_due() with the phase reduced once
  heartbeat_ticks_ = config.heartbeat_ticks;
  // Heartbeats staggered by joint, so that no two fall into the same node cycle.
  heartbeat_phase_ticks_ = static_cast<std::uint32_t>(config.joint) * (config.heartbeat_ticks / (protocol::kMaxJoints + 1));
  torque_limit_Nm_ = torque_limit_Nm;
  inbox_ = protocol::JointInbox(config.joint, config.classic, config.max_counter_gap, config.counter_sync_frames);
  stager_.reset(config.params);
  tx_ = TxQueue(config.joint);
  view_ = JointState::kBoot;
  latest_ = Telemetry{};
  posted_ = scope_posted_ = 0;
  uploading_ = false;
  upload_index_ = 0;
  commit_ = PendingCommit{};
  save_ = PendingSave{};
  identity_ = config.identity;
  bootloader_requested_ = false;
  storage_ = config.storage;
  last_tick_ = ticks_missed_ = rx_lost_ = events_lost_ = 0;
  state_counter_ = emergency_counter_ = ack_counter_ = heartbeat_counter_ = 0;
  scope_status_counter_ = scope_data_counter_ = 0;
}

inline void JointBackground::refresh_view(BoardChannels& ch) {
  ch.telemetry.read(latest_);
  if (latest_.requests_applied == posted_) view_ = latest_.state;  // else the prediction (pending requests) stands
}

bool JointBackground::post(const ControlRequest& r, BoardChannels& ch) {
  // Room by construction: receive() takes a frame only while the queue has some (a frame posts at
  // most one request). Were it full after all, the request is lost and counted (the queue's
  // overflows), and neither the count nor the prediction moves.
  if (!ch.requests.push(r)) return false;
  ++posted_;
  view_ = after_request(view_, r.kind);
  return true;
}

void JointBackground::receive(BoardChannels& ch) {
  if (ch.rx.front() == nullptr) return;
  refresh_view(ch);
  while (const protocol::CanFrame* f = ch.rx.front()) {
    if (ch.requests.full()) break;  // the frame waits for the control interrupt to take a request
    if ((commit_.pending || save_.saving) && f->id == protocol::frame_id(protocol::kParamWriteLayout, joint_)) break;  // and for the commit's or save's fate
    const auto kind = inbox_.receive(*f, message_);
    ch.rx.pop();
    if (kind != protocol::JointInbox::Kind::kNone) handle(message_, ch);
  }
}

void JointBackground::emit_scope_status(ScopePhase phase, std::uint16_t captured, const TauDotState& start) {
  protocol::ScopeStatusMsg st;
  st.phase = phase;
  st.captured = captured;
  st.counter = scope_status_counter_++;
  st.previous_tau_raw = start.previous_tau.raw();
  st.tau_dot_raw = start.tau_dot.raw();
  st.has_previous = start.has_previous;
  tx_.push(protocol::encode_scope_status(st, joint_));
}

void JointBackground::handle_upload() {
  const bool complete = latest_.scope_phase == ScopePhase::kComplete && !scope_request_pending();
  if (complete && view_ == JointState::kEnabled) {
    emit_scope_status(ScopePhase::kRefusedEnabled, latest_.scope_captured, latest_.scope_start);
  } else if (complete) {
    uploading_ = true;
    upload_index_ = 0;
    emit_scope_status(ScopePhase::kComplete, latest_.scope_captured, latest_.scope_start);  // the header: count and start state
  } else {
    emit_scope_status(latest_.scope_phase, latest_.scope_captured, latest_.scope_start);  // nothing to upload yet
  }
}

void JointBackground::handle(const protocol::JointInbox::Message& m, BoardChannels& ch) {
  using Kind = protocol::JointInbox::Kind;
  switch (m.kind) {
    case Kind::kNodeHeartbeat:
      if (m.heartbeat.version_major != protocol::kVersionMajor) {
        if (after_request(view_, RequestKind::kVersionMismatch) != view_) post(request(RequestKind::kVersionMismatch), ch);
      } else if (view_ == JointState::kBoot) {
        post(request(RequestKind::kNodeAlive), ch);
      }
      break;
    case Kind::kCommand: {
      if (view_ == JointState::kFault || view_ == JointState::kSafeStop) break;  // nothing is kept until a reset
      Command& c = ch.command.next();
      // |u| clamped here, once per command rather than every tick (the limit is the config's).
      c.u_Nm = fx::clamp(from_wire(m.command.u[joint_ - 1]), -torque_limit_Nm_, torque_limit_Nm_);
      c.after_requests = posted_;
      ch.command.publish();
      break;
    }
    case Kind::kControl: {
      RequestKind k = RequestKind::kEnable;
      switch (m.control.command) {
        case ControlCommand::kEnable: k = RequestKind::kEnable; break;
        case ControlCommand::kDisable: k = RequestKind::kDisable; break;
        case ControlCommand::kStop: k = RequestKind::kStop; break;
        case ControlCommand::kReset: k = RequestKind::kReset; break;
        default: return;
      }
      if (after_request(view_, k) == view_) break;  // does not apply in this state
      if (k == RequestKind::kReset) inbox_.reset_counters();  // every stream resynchronizes after the reset
      post(request(k), ch);
      break;
    }
    case Kind::kParamWrite: {
      if (m.param.param == protocol::kSaveParam && m.param.op == protocol::ParamOp::kCommit) {
        start_save(m.param);
        break;
      }
      ControlRequest r;
      const ParamStager::Result result = stager_.handle(m.param, view_, r, ch.committed);
      if (!result.commit) {
        ack(m.param, result.status);
      } else if (post(r, ch)) {  // takes effect at the control interrupt's next tick boundary: acked then
        commit_ = {true, posted_, latest_.coefficients_refused, m.param, ch.committed.limits.torque_limit_Nm};
      } else {
        stager_.settle(false);
        ack(m.param, protocol::AckStatus::kNotWhileEnabled);
      }
      break;
    }
    case Kind::kScopeRequest:
      if (m.scope.op == protocol::ScopeOp::kUpload) {
        handle_upload();
      } else {
        // A new capture or an abort ends an upload: at the next pass (after_tick), as the request is pending.
        ControlRequest r = request(m.scope.op == protocol::ScopeOp::kArm ? RequestKind::kScopeArm : RequestKind::kScopeAbort);
        r.trigger = m.scope.trigger;
        r.scope_ticks = m.scope.ticks;
        post(r, ch);
        scope_posted_ = posted_;  // the buffer may change once the control interrupt has applied this one
      }
      break;
    case Kind::kBoardQuery:
      answer(m.query);
      break;
    case Kind::kBootCommand:
      answer_boot(m.boot);
      break;
    case Kind::kNone:
      break;
  }
}

// A save request: the active set into the storage, one flash operation a pass (step_save), acked
// when it ends. Only while the board accepts parameters (the motor off).
void JointBackground::start_save(const protocol::ParamWriteMsg& p) {
  if (!accepts_parameters(view_)) {
    ack(p, protocol::AckStatus::kNotWhileEnabled);
  } else if (p.value_bits != protocol::kSaveValue) {
    ack(p, protocol::AckStatus::kUnknownParam);  // a commit of parameter 63 without the save key: not a save
  } else if (storage_ == nullptr) {
    ack(p, protocol::AckStatus::kNoStorage);
  } else if (!storage_->begin_save(stager_.active())) {
    ack(p, protocol::AckStatus::kSaveFailed);
  } else {
    save_ = {true, p};
  }
}

void JointBackground::step_save() {
  const ParamsStorage::Step s = storage_->step();
  if (s == ParamsStorage::Step::kBusy) return;
  save_.saving = false;
  ack(save_.frame, s == ParamsStorage::Step::kDone ? protocol::AckStatus::kSaved : protocol::AckStatus::kSaveFailed);
}

bool JointBackground::info_page(std::uint8_t page, std::uint32_t& value) const {
  using protocol::InfoPage;
  const auto base = static_cast<std::uint8_t>(InfoPage::kParamBase);
  if (page >= base) {
    const TorqueLoopFieldInfo* info = field_info(static_cast<TorqueLoopField>(page - base));
    if (info == nullptr) return false;
    value = std::bit_cast<std::uint32_t>(static_cast<float>(stager_.active().*(info->member)));
    return true;
  }
  switch (static_cast<InfoPage>(page)) {
    case InfoPage::kHardware: value = identity_.hardware; return true;
    case InfoPage::kFirmwareVersion: value = identity_.firmware_version; return true;
    case InfoPage::kBuildId: value = identity_.build_id; return true;
    case InfoPage::kBootloaderVersion: value = identity_.bootloader_version; return true;
    case InfoPage::kConfigCrc: value = stager_.active_crc(); return true;
    case InfoPage::kUniqueId0: value = identity_.unique_id[0]; return true;
    case InfoPage::kUniqueId1: value = identity_.unique_id[1]; return true;
    case InfoPage::kUniqueId2: value = identity_.unique_id[2]; return true;
    case InfoPage::kStreamCounters: value = inbox_.stream_counters(); return true;
    default: return false;
  }
}

// A firmware update's begin: taken only while the motor is off and the brake holds (boot or
// ready); the platform then resets into its bootloader (JointApp::bootloader_requested()).
void JointBackground::answer_boot(const protocol::BootCommandMsg& c) {
  const bool enter = c.op == protocol::BootOp::kBegin && accepts_parameters(view_);
  bootloader_requested_ = bootloader_requested_ || enter;
  tx_.push(protocol::encode_boot_status({protocol::BootPhase::kApplication, static_cast<std::uint8_t>(enter ? 1 : 0), 0, c.counter}, joint_));
}

// Only while not enabled (kBoardQueryLayout: outside the cyclic schedule's bus budget).
void JointBackground::answer(const protocol::BoardQueryMsg& q) {
  if (view_ == JointState::kEnabled) return;
  protocol::BoardInfoMsg info;
  info.page = q.page;
  info.known = info_page(q.page, info.value);
  if (!info.known) info.value = 0;
  info.counter = q.counter;
  tx_.push(protocol::encode_board_info(info, joint_));
}

// Frames lost in the receive ring or as events: in the count the heartbeat carries.
inline void JointBackground::count_lost(BoardChannels& ch) {
  const std::uint32_t rx = ch.rx.overflows(), events = ch.events.overflows();
  if (rx == rx_lost_ && events == events_lost_) return;
  tx_.count_dropped((rx - rx_lost_) + (events - events_lost_));
  rx_lost_ = rx;
  events_lost_ = events;
}

void JointBackground::ack(const protocol::ParamWriteMsg& p, protocol::AckStatus status) {
  tx_.push(protocol::encode_param_ack({p.param, p.op, static_cast<std::uint8_t>(status), ack_counter_++}, joint_));
}

// While a commit is pending: it is acked with what the control interrupt did: applied, or refused because the board
// no longer accepted parameters when its request came up (a safe stop in between).
void JointBackground::settle_commit() {
  if (static_cast<std::int32_t>(latest_.requests_applied - commit_.request) < 0) return;
  const bool applied = latest_.coefficients_refused == commit_.refused_before;
  stager_.settle(applied);
  if (applied) torque_limit_Nm_ = commit_.torque_limit_Nm;
  commit_.pending = false;
  ack(commit_.frame, applied ? protocol::AckStatus::kApplied : protocol::AckStatus::kNotWhileEnabled);
}

void JointBackground::after_tick(BoardChannels& ch, const ScopeRecorder& scope) {
  refresh_view(ch);
  if (commit_.pending) settle_commit();
  if (save_.saving) step_save();
  const Telemetry& t = latest_;
  while (const ControlEvent* e = ch.events.front()) {
    if (e->kind == ControlEvent::Kind::kEmergency) {
      tx_.push(protocol::encode_emergency({e->fault, e->state, emergency_counter_++}, joint_));
    } else {
      emit_scope_status(e->phase, e->captured, e->start);
    }
    ch.events.pop();
  }
  count_lost(ch);
  if (t.tick == last_tick_) return;  // no new tick
  if (t.tick - last_tick_ > 1) ticks_missed_ += t.tick - last_tick_ - 1;
  last_tick_ = t.tick;

  if (uploading_ && (t.scope_phase != ScopePhase::kComplete || scope_request_pending())) uploading_ = false;
  if (uploading_ && t.state != JointState::kEnabled) {
    protocol::ScopeDataMsg d;
    d.index = upload_index_;
    d.counter = scope_data_counter_++;
    for (int r = 0; r < protocol::kScopeRecordsPerFrame; ++r) {
      const int k = upload_index_ + r;
      if (k < t.scope_captured) d.records[r] = scope.at(k);
    }
    tx_.push(protocol::encode_scope_data(d, joint_));
    upload_index_ = static_cast<std::uint16_t>(upload_index_ + protocol::kScopeRecordsPerFrame);
    if (upload_index_ >= t.scope_captured) uploading_ = false;
  }

  if (t.state != JointState::kBoot && state_due(t.tick, state_period_ticks_, state_phase_ticks_)) {
    protocol::StateMsg s;
    s.theta = t.sample.theta;
    s.theta_dot = t.sample.theta_dot;
    s.tau = fx::convert<protocol::kTorqueFrac>(t.sample.tau_Nm);
    s.state = t.state;
    s.fault = t.fault;
    s.counter = state_counter_++;
    // In place in their slots: no frame built and copied (the node cycle's budget).
    if (classic_) {
      if (protocol::CanFrame* f = tx_.slot(protocol::frame_id(protocol::kStateALayout, joint_))) protocol::encode_state_a(s, joint_, *f);
      if (protocol::CanFrame* f = tx_.slot(protocol::frame_id(protocol::kStateBLayout, joint_))) protocol::encode_state_b(s, joint_, *f);
    } else if (protocol::CanFrame* f = tx_.slot(protocol::frame_id(protocol::kStateLayout, joint_))) {
      protocol::encode_state(s, joint_, *f);
    }
  }
  if (t.tick % heartbeat_ticks_ == heartbeat_phase_ticks_) {
    protocol::HeartbeatMsg h;
    h.state = t.state;
    h.fault = t.fault;
    h.counter = heartbeat_counter_++;
    // Its slot first: a reply it pushes out is in its own count.
    if (protocol::CanFrame* f = tx_.slot(protocol::frame_id(protocol::kJointHeartbeatLayout, joint_))) {
      protocol::encode_joint_heartbeat(h, {tx_.dropped()}, joint_, *f);
    }
  }
}

}  // namespace flex::fw
