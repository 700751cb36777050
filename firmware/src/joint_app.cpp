#include "flex/firmware/joint_app.hpp"

#include <bit>

#include "flex/protocol/joint_heartbeat.hpp"

namespace flex::fw {

namespace {

using protocol::AckStatus;
using protocol::ControlCommand;
using protocol::FaultCode;
using protocol::JointState;
using protocol::ParamOp;

// u from the wire (Q9.6) in the loop's format (Q10.21): exact, a shift.
TorqueQ from_wire(protocol::TorqueWire u) { return fx::convert<TorqueQ::kFracBits>(u); }

template <typename Q>
Q clamp(Q v, Q lo, Q hi) {
  return v.raw() < lo.raw() ? lo : v.raw() > hi.raw() ? hi : v;
}


double binary32(std::uint32_t bits) { return static_cast<double>(std::bit_cast<float>(bits)); }

// The staged set's field for a parameter id (the TorqueLoopField numbering); nullptr if unknown.
double* field(TorqueLoopParams& p, std::uint8_t id) {
  switch (static_cast<TorqueLoopField>(id)) {
    case TorqueLoopField::kRate: return &p.rate_hz;
    case TorqueLoopField::kMotorInertia: return &p.motor_inertia_kgm2;
    case TorqueLoopField::kDesiredMotorInertia: return &p.desired_motor_inertia_kgm2;
    case TorqueLoopField::kStiffness: return &p.stiffness_Nm_per_rad;
    case TorqueLoopField::kDamping: return &p.damping_Nms_per_rad;
    case TorqueLoopField::kTorqueDerivativeGain: return &p.torque_derivative_gain_Nms_per_rad;
    case TorqueLoopField::kCutoff: return &p.tau_dot_cutoff_hz;
    case TorqueLoopField::kMotorTorqueLimit: return &p.motor_torque_limit_Nm;
    default: return nullptr;
  }
}

// The frames a tick must send whatever else it has to say: the emergency, the state and the
// heartbeat. At most one emergency a tick (it enters the safe stop, which nothing re-enters
// within the tick), two state halves (classic) and one heartbeat.
constexpr int kMaxUrgentFrames = 4;
static_assert(JointOutputs::kFrameSlots >= kMaxUrgentFrames, "the urgent frames must fit a tick's slots");

bool urgent(std::uint32_t id, int joint) {
  using namespace protocol;
  return id == frame_id(kEmergencyLayout, joint) || id == frame_id(kStateLayout, joint) ||
         id == frame_id(kStateALayout, joint) || id == frame_id(kStateBLayout, joint) ||
         id == frame_id(kJointHeartbeatLayout, joint);
}

bool elapsed(std::uint32_t now, std::uint32_t since, std::uint32_t ticks) { return now - since >= ticks; }

}  // namespace

bool JointApp::create(const JointAppConfig& config, JointApp& app) {
  if (config.joint < 1 || config.joint > protocol::kMaxJoints || config.state_period_ticks < 1 ||
      config.watchdog_ticks < 1 || config.heartbeat_ticks < 1 || config.max_counter_gap < 0 ||
      config.counter_sync_frames < 1) {
    return false;
  }
  TorqueLoopCoefficients c;
  if (!design_torque_loop(config.params, c).ok()) return false;
  MotorResidualCoefficients rc;
  if (!design_motor_residual(config.residual_bandwidth_rad_per_s, config.params.motor_inertia_kgm2, config.params.rate_hz, rc)) {
    return false;
  }
  // In place, member by member: a JointApp holds the scope's buffer (3 KiB), too large for a
  // temporary on the board's 2 KiB stack budget. Every member is set (the buffer's content is
  // unused until a capture writes it).
  app.config_ = config;
  app.params_ = config.params;
  app.staged_ = TorqueLoopParams{};
  app.staging_ = false;
  app.loop_ = TorqueLoop(c);
  app.residual_ = MotorResidual(rc);
  app.window_theta_ = protocol::ThetaWire::zero();
  app.window_start_ = 0;
  app.window_step_limit_ = static_cast<std::int64_t>(config.encoder_step_limit_rad.raw()) * kCheckTicks;  // exact
  app.was_bus_off_ = false;
  app.bus_off_count_ = 0;
  app.frames_dropped_ = 0;
  app.inbox_ = protocol::JointInbox(config.joint, config.classic, config.max_counter_gap, config.counter_sync_frames);
  app.state_ = protocol::JointState::kBoot;
  app.fault_ = protocol::FaultCode::kNone;
  app.now_ = app.watchdog_deadline_ = app.safe_stop_since_ = 0;
  app.u_received_ = app.u_applied_ = TorqueQ::zero();
  app.have_command_ = app.bumpless_ = app.hold_from_tau_ = false;
  app.state_counter_ = app.emergency_counter_ = app.ack_counter_ = app.heartbeat_counter_ = 0;
  app.scope_phase_ = protocol::ScopePhase::kIdle;
  app.scope_trigger_ = protocol::ScopeTrigger::kNow;
  app.scope_start_ = TauDotState{};
  app.scope_ticks_ = app.scope_count_ = app.upload_index_ = 0;
  app.scope_status_counter_ = app.scope_data_counter_ = 0;
  return true;
}

int JointApp::slot(std::uint32_t id, JointOutputs& out) {
  if (out.frame_count < JointOutputs::kFrameSlots) return out.frame_count++;
  // More frames than a tick's slots (several replies at once): one is lost, counted, and the
  // count saturates at what the heartbeat can carry rather than wrap.
  if (frames_dropped_ < protocol::kMaxFramesDropped) ++frames_dropped_;
  if (!urgent(id, config_.joint)) return -1;  // a reply: the latest one is lost
  // An urgent frame takes the latest reply's slot; the frames after it keep their order.
  int k = JointOutputs::kFrameSlots - 1;
  while (k >= 0 && urgent(out.frames[k].id, config_.joint)) --k;
  if (k < 0) return -1;  // every slot urgent already: this one is the frame lost
  for (; k < JointOutputs::kFrameSlots - 1; ++k) out.frames[k] = out.frames[k + 1];
  return JointOutputs::kFrameSlots - 1;
}

void JointApp::emit(const protocol::CanFrame& f, JointOutputs& out) {
  const int k = slot(f.id, out);
  if (k >= 0) out.frames[k] = f;
}

void JointApp::enter_safe_stop(FaultCode why, JointOutputs& out) {
  state_ = JointState::kSafeStop;
  fault_ = why;
  safe_stop_since_ = now_;
  hold_from_tau_ = true;  // the torque to hold is the one the joint carries now (tick())
  have_command_ = false;  // the node's last u dies with the stop: after a reset only a new command moves the joint
  emit(protocol::encode_emergency({why, state_, emergency_counter_++}, config_.joint), out);
}

// u is within +-torque_limit already (clamped on receipt); the step from the last applied u.
TorqueQ JointApp::limited_command(TorqueQ u) {
  return clamp(u, u_applied_ - config_.torque_step_limit_Nm, u_applied_ + config_.torque_step_limit_Nm);
}

void JointApp::handle_param(const protocol::ParamWriteMsg& p, JointOutputs& out) {
  AckStatus status = AckStatus::kStaged;
  if (state_ != JointState::kReady && state_ != JointState::kBoot) {
    status = AckStatus::kNotWhileEnabled;  // never while the loop runs, nor in a safe stop or fault
  } else if (p.op == ParamOp::kAbort) {
    staging_ = false;
    status = AckStatus::kAborted;
  } else if (p.op == ParamOp::kStage) {
    if (!staging_) staged_ = params_;
    double* f = field(staged_, p.param);
    if (f == nullptr) {
      status = AckStatus::kUnknownParam;
    } else {
      *f = binary32(p.value_bits);
      staging_ = true;
    }
  } else if (!staging_) {
    status = AckStatus::kNothingStaged;
  } else {
    // Commit: the whole staged set is validated and converted, then swapped in at once.
    TorqueLoopCoefficients c;
    ParamCheck check = design_torque_loop(staged_, c);
    MotorResidualCoefficients rc;
    if (check.ok() && !design_motor_residual(config_.residual_bandwidth_rad_per_s, staged_.motor_inertia_kgm2, staged_.rate_hz, rc)) {
      check = {ParamStatus::kResidualGainOutOfRange, TorqueLoopField::kMotorInertia};
    }
    staging_ = false;
    if (check.ok()) {
      params_ = staged_;
      loop_.set_coefficients(c);
      residual_ = MotorResidual(rc);
      status = AckStatus::kApplied;
    } else {
      status = static_cast<AckStatus>(static_cast<std::uint8_t>(AckStatus::kInvalidBase) +
                                      static_cast<std::uint8_t>(check.status));
    }
  }
  emit(protocol::encode_param_ack({p.param, p.op, static_cast<std::uint8_t>(status), ack_counter_++}, config_.joint), out);
}

void JointApp::emit_scope_status(protocol::ScopePhase phase, JointOutputs& out) {
  protocol::ScopeStatusMsg st;
  st.phase = phase;
  st.captured = scope_count_;
  st.counter = scope_status_counter_++;
  st.previous_tau_raw = scope_start_.previous_tau.raw();
  st.tau_dot_raw = scope_start_.tau_dot.raw();
  st.has_previous = scope_start_.has_previous;
  emit(protocol::encode_scope_status(st, config_.joint), out);
}

void JointApp::handle_scope(const protocol::ScopeRequestMsg& r, JointOutputs& out) {
  using protocol::ScopePhase;
  switch (r.op) {
    case protocol::ScopeOp::kArm:
      scope_phase_ = ScopePhase::kArmed;
      scope_trigger_ = r.trigger;
      scope_ticks_ = r.ticks;
      scope_count_ = 0;
      scope_start_ = {};
      emit_scope_status(scope_phase_, out);
      break;
    case protocol::ScopeOp::kUpload:
      if ((scope_phase_ == ScopePhase::kComplete || scope_phase_ == ScopePhase::kUploading) && state_ == JointState::kEnabled) {
        emit_scope_status(ScopePhase::kRefusedEnabled, out);
      } else if (scope_phase_ == ScopePhase::kComplete || scope_phase_ == ScopePhase::kUploading) {
        scope_phase_ = ScopePhase::kUploading;
        upload_index_ = 0;
        emit_scope_status(ScopePhase::kComplete, out);  // the header of the upload: count and start state
      } else {
        emit_scope_status(scope_phase_, out);  // nothing to upload yet
      }
      break;
    case protocol::ScopeOp::kAbort:
      scope_phase_ = ScopePhase::kIdle;
      scope_count_ = 0;
      emit_scope_status(scope_phase_, out);
      break;
  }
}

TorqueQ JointApp::loop_step(TorqueQ u, TorqueQ tau, bool entering, JointOutputs& out) {
  using protocol::ScopePhase;
  using protocol::ScopeTrigger;
  // entering: the first tick of enabled (after an enable) or of safe stop.
  const bool triggered = scope_trigger_ == ScopeTrigger::kNow ||
                         (entering && scope_trigger_ == ScopeTrigger::kEnable && state_ == JointState::kEnabled) ||
                         (entering && scope_trigger_ == ScopeTrigger::kSafeStop && state_ == JointState::kSafeStop);
  if (scope_phase_ == ScopePhase::kArmed && triggered) {
    scope_phase_ = ScopePhase::kCapturing;
    scope_start_ = loop_.estimator_state();
    emit_scope_status(scope_phase_, out);
  }
  const TorqueQ tau_m = loop_.step(u, tau).tau_m_Nm;
  if (scope_phase_ == ScopePhase::kCapturing) {
    scope_[scope_count_++] = {tau.raw(), u.raw(), tau_m.raw()};
    if (scope_count_ >= scope_ticks_) {
      scope_phase_ = ScopePhase::kComplete;
      emit_scope_status(scope_phase_, out);
    }
  }
  return tau_m;
}

void JointApp::handle(const protocol::JointInbox::Message& m, JointOutputs& out) {
  using Kind = protocol::JointInbox::Kind;
  switch (m.kind) {
    case Kind::kNodeHeartbeat:
      if (m.heartbeat.version_major != protocol::kVersionMajor) {
        if (state_ != JointState::kFault && state_ != JointState::kSafeStop) enter_safe_stop(FaultCode::kVersionMismatch, out);
      } else if (state_ == JointState::kBoot) {
        state_ = JointState::kReady;
      }
      break;
    case Kind::kCommand:
      if (state_ == JointState::kFault || state_ == JointState::kSafeStop) break;  // nothing is kept until a reset
      // |u| clamped here, once per command rather than every tick (the limit is the config's).
      u_received_ = clamp(from_wire(m.command.u[config_.joint - 1]), -config_.torque_limit_Nm, config_.torque_limit_Nm);
      have_command_ = true;
      if (state_ == JointState::kEnabled) watchdog_deadline_ = now_ + config_.watchdog_ticks;  // only valid commands feed it
      break;
    case Kind::kControl:
      if (m.control.command == ControlCommand::kEnable && state_ == JointState::kReady) {
        state_ = JointState::kEnabled;
        watchdog_deadline_ = now_ + config_.watchdog_ticks;  // armed at enable
        bumpless_ = true;  // u starts from the torque the joint carries now (tick()); the loop is at rest (reset every tick not enabled)
      } else if (m.control.command == ControlCommand::kDisable && state_ == JointState::kEnabled) {
        state_ = JointState::kReady;
      } else if (m.control.command == ControlCommand::kStop &&
                 (state_ == JointState::kEnabled || state_ == JointState::kReady)) {
        enter_safe_stop(FaultCode::kNodeRequest, out);
      } else if (m.control.command == ControlCommand::kReset && state_ == JointState::kFault) {
        state_ = JointState::kReady;
        fault_ = FaultCode::kNone;
        inbox_.reset_counters();  // every stream resynchronizes after the reset
      }
      break;
    case Kind::kParamWrite:
      handle_param(m.param, out);
      break;
    case Kind::kScopeRequest:
      handle_scope(m.scope, out);
      break;
    case Kind::kNone:
      break;
  }
}

// At enable (the motor was off until now): the checks' window and the residual start here.
void JointApp::start_checks(const JointInputs& in) {
  residual_.reset(in.theta_dot);
  window_theta_ = in.theta;
  window_start_ = now_;
}

// Bus-off, the encoder's motion since the last check, over-speed, the torque sensor's range, the
// residual over the ticks since the last check.
FaultCode JointApp::window_checks(const JointInputs& in) {
  if (in.bus_off) return FaultCode::kBusOff;
  // The encoder first: a jump also shows as a huge theta' (differenced from the same encoder).
  // Exact in 64 bits (two 32-bit readings differ by less than 2^32), neither wrapped nor
  // saturated: theta is an absolute position, not a count that rolls over, so a move across the
  // range is a jump and must never wrap into a small step.
  const std::int64_t step = static_cast<std::int64_t>(in.theta.raw()) - window_theta_.raw();
  window_theta_ = in.theta;
  if (window_step_limit_ > 0 && (step > window_step_limit_ || step < -window_step_limit_)) return FaultCode::kEncoder;
  if (in.theta_dot.raw() > config_.speed_limit_rad_per_s.raw() || in.theta_dot.raw() < -config_.speed_limit_rad_per_s.raw()) {
    return FaultCode::kOverSpeed;
  }
  const std::int32_t tau_limit = config_.torque_sensor_limit_Nm.raw();
  if (tau_limit > 0 && (in.tau_Nm.raw() >= tau_limit || in.tau_Nm.raw() <= -tau_limit)) return FaultCode::kTorqueSensor;
  const auto ticks = static_cast<std::int32_t>(now_ - window_start_);
  window_start_ = now_;
  const std::int32_t r = residual_.update(in.theta_dot, ticks).raw();
  const std::int32_t r_limit = config_.residual_limit_Nm.raw();
  if (r_limit > 0 && (r > r_limit || r < -r_limit)) return FaultCode::kTorqueSensor;
  return FaultCode::kNone;
}

JointOutputs JointApp::tick(const protocol::CanFrame* received, int count, const JointInputs& in) {
  JointOutputs out;
  tick(received, count, in, out);
  return out;
}

void JointApp::tick(const protocol::CanFrame* received, int count, const JointInputs& in, JointOutputs& out) {
  out.frame_count = 0;  // the frames beyond the count are stale: not cleared (the tick's budget)
  ++now_;
  for (int i = 0; i < count; ++i) {
    const auto m = inbox_.receive(received[i]);
    if (m.kind != protocol::JointInbox::Kind::kNone) handle(m, out);
  }
  // Supervision every kCheckTicks ticks (the board's instruction budget is per tick): bus-off,
  // over-speed and the sensors. A bus-off lasts at least its recovery (128 x 11 recessive bits,
  // 1.4 ms at 1 Mbit/s), longer than the 4 ticks (1.33 ms at 3 kHz) between checks.
  const bool check_now = (now_ & (kCheckTicks - 1)) == 0;
  if (check_now && in.bus_off != was_bus_off_) {
    if (in.bus_off) ++bus_off_count_;
    was_bus_off_ = in.bus_off;
  }
  if (state_ == JointState::kEnabled) {
    if (static_cast<std::int32_t>(now_ - watchdog_deadline_) > 0) {
      enter_safe_stop(FaultCode::kCommandTimeout, out);
    } else if (bumpless_) {
      start_checks(in);
    } else if (check_now) {
      const FaultCode f = window_checks(in);
      if (f != FaultCode::kNone) enter_safe_stop(f, out);
    }
  }
  if (state_ == JointState::kSafeStop && elapsed(now_, safe_stop_since_, config_.brake_engage_ticks)) {
    state_ = JointState::kFault;  // the brake holds: the reaction is complete, the fault latched
  }

  switch (state_) {  // every state sets the motor torque and the brake
    case JointState::kEnabled: {
      if (bumpless_) {  // from the torque the brake was holding, not from zero: no jolt at enable
        u_applied_ = clamp(in.tau_Nm, -config_.torque_limit_Nm, config_.torque_limit_Nm);
      }
      const bool entering = bumpless_;
      bumpless_ = false;
      u_applied_ = limited_command(have_command_ ? u_received_ : TorqueQ::zero());
      out.motor_torque_Nm = loop_step(u_applied_, in.tau_Nm, entering, out);
      residual_.accumulate(out.motor_torque_Nm, in.tau_Nm);  // what acts on the motor until the next tick
      out.brake = false;
      break;
    }
    case JointState::kSafeStop: {
      const bool entering = hold_from_tau_;
      if (hold_from_tau_) {
        u_applied_ = clamp(in.tau_Nm, -config_.torque_limit_Nm, config_.torque_limit_Nm);
        hold_from_tau_ = false;
      }
      // The torque measured at the stop, with local damping on the motor, through the torque loop, while the brake engages.
      const TorqueQ damping = fx::mul<TorqueQ::kFracBits>(config_.safe_stop_damping_Nms_per_rad, in.theta_dot);
      out.motor_torque_Nm = loop_step(u_applied_ - damping, in.tau_Nm, entering, out);
      out.brake = true;
      break;
    }
    default:
      out.motor_torque_Nm = TorqueQ::zero();
      out.brake = true;
      loop_.reset();  // every tick the motor is off: an enable starts the loop (and its tau' estimator) from rest
      if (scope_phase_ == protocol::ScopePhase::kCapturing) {  // the loop stopped: the capture ends here
        scope_phase_ = protocol::ScopePhase::kComplete;
        emit_scope_status(scope_phase_, out);
      }
      break;
  }
  if (scope_phase_ == protocol::ScopePhase::kUploading && state_ != JointState::kEnabled) {
    protocol::ScopeDataMsg d;
    d.index = upload_index_;
    d.counter = scope_data_counter_++;
    for (int r = 0; r < protocol::kScopeRecordsPerFrame; ++r) {
      const int k = upload_index_ + r;
      if (k < scope_count_) d.records[r] = scope_[k];
    }
    emit(protocol::encode_scope_data(d, config_.joint), out);
    upload_index_ = static_cast<std::uint16_t>(upload_index_ + protocol::kScopeRecordsPerFrame);
    if (upload_index_ >= scope_count_) scope_phase_ = protocol::ScopePhase::kComplete;
  }

  if (state_ != JointState::kBoot && now_ % config_.state_period_ticks == config_.state_phase_ticks % config_.state_period_ticks) {
    protocol::StateMsg s;
    s.theta = in.theta;
    s.theta_dot = in.theta_dot;
    s.tau = fx::convert<protocol::kTorqueFrac>(in.tau_Nm);
    s.state = state_;
    s.fault = fault_;
    s.counter = state_counter_++;
    if (config_.classic) {
      emit(protocol::encode_state_a(s, config_.joint), out);
      emit(protocol::encode_state_b(s, config_.joint), out);
    } else {
      emit(protocol::encode_state(s, config_.joint), out);
    }
  }
  // Heartbeats staggered by joint, so that no two fall into the same node cycle.
  const std::uint32_t phase = static_cast<std::uint32_t>(config_.joint) * (config_.heartbeat_ticks / (protocol::kMaxJoints + 1));
  if (now_ % config_.heartbeat_ticks == phase) {
    protocol::HeartbeatMsg h;
    h.state = state_;
    h.fault = fault_;
    h.counter = heartbeat_counter_++;
    // Its slot first: a reply it pushes out is in its own count.
    const int k = slot(protocol::frame_id(protocol::kJointHeartbeatLayout, config_.joint), out);
    if (k >= 0) out.frames[k] = protocol::encode_joint_heartbeat(h, {frames_dropped_}, config_.joint);
  }
}

}  // namespace flex::fw
