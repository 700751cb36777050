#include "flex/firmware/joint_app.hpp"

#include <bit>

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

bool elapsed(std::uint32_t now, std::uint32_t since, std::uint32_t ticks) { return now - since >= ticks; }

}  // namespace

bool JointApp::create(const JointAppConfig& config, JointApp& app) {
  if (config.joint < 1 || config.joint > protocol::kMaxJoints || config.state_period_ticks < 1 ||
      config.watchdog_ticks < 1 || config.heartbeat_ticks < 1 || config.max_counter_gap < 0) {
    return false;
  }
  TorqueLoopCoefficients c;
  if (!design_torque_loop(config.params, c).ok()) return false;
  JointApp a;
  a.config_ = config;
  a.params_ = config.params;
  a.loop_ = TorqueLoop(c);
  a.inbox_ = protocol::JointInbox(config.joint, config.classic, config.max_counter_gap);
  app = a;
  return true;
}

void JointApp::emit(const protocol::CanFrame& f, JointOutputs& out) {
  if (out.frame_count < static_cast<int>(sizeof out.frames / sizeof out.frames[0])) out.frames[out.frame_count++] = f;
}

void JointApp::enter_safe_stop(FaultCode why, JointOutputs& out) {
  state_ = JointState::kSafeStop;
  fault_ = why;
  safe_stop_since_ = now_;
  hold_from_tau_ = true;  // the torque to hold is the one the joint carries now (tick())
  emit(protocol::encode_emergency({why, state_, emergency_counter_++}, config_.joint), out);
}

TorqueQ JointApp::limited_command(TorqueQ u) {
  const TorqueQ bounded = clamp(u, -config_.torque_limit_Nm, config_.torque_limit_Nm);
  return clamp(bounded, u_applied_ - config_.torque_step_limit_Nm, u_applied_ + config_.torque_step_limit_Nm);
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
    const ParamCheck check = design_torque_loop(staged_, c);
    staging_ = false;
    if (check.ok()) {
      params_ = staged_;
      loop_.set_coefficients(c);
      status = AckStatus::kApplied;
    } else {
      status = static_cast<AckStatus>(static_cast<std::uint8_t>(AckStatus::kInvalidBase) +
                                      static_cast<std::uint8_t>(check.status));
    }
  }
  emit(protocol::encode_param_ack({p.param, p.op, static_cast<std::uint8_t>(status), ack_counter_++}, config_.joint), out);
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
      if (state_ == JointState::kFault || state_ == JointState::kSafeStop) break;  // nothing moves until reset
      u_received_ = from_wire(m.command.u[config_.joint - 1]);
      have_command_ = true;
      if (state_ == JointState::kEnabled) watchdog_deadline_ = now_ + config_.watchdog_ticks;  // only valid commands feed it
      break;
    case Kind::kControl:
      if (m.control.command == ControlCommand::kEnable && state_ == JointState::kReady) {
        state_ = JointState::kEnabled;
        watchdog_deadline_ = now_ + config_.watchdog_ticks;  // armed at enable
        bumpless_ = true;  // u starts from the torque the joint carries now (tick())
        loop_.reset();
      } else if (m.control.command == ControlCommand::kDisable && state_ == JointState::kEnabled) {
        state_ = JointState::kReady;
      } else if (m.control.command == ControlCommand::kStop &&
                 (state_ == JointState::kEnabled || state_ == JointState::kReady)) {
        enter_safe_stop(FaultCode::kNodeRequest, out);
      } else if (m.control.command == ControlCommand::kReset && state_ == JointState::kFault) {
        state_ = JointState::kReady;
        fault_ = FaultCode::kNone;
        have_command_ = false;
        inbox_.reset_counters();  // every stream resynchronizes after the reset
      }
      break;
    case Kind::kParamWrite:
      handle_param(m.param, out);
      break;
    case Kind::kNone:
      break;
  }
}

JointOutputs JointApp::tick(const protocol::CanFrame* received, int count, const JointInputs& in) {
  JointOutputs out;
  tick(received, count, in, out);
  return out;
}

void JointApp::tick(const protocol::CanFrame* received, int count, const JointInputs& in, JointOutputs& out) {
  out.motor_torque_Nm = TorqueQ::zero();
  out.brake = true;
  out.frame_count = 0;  // the frames beyond the count are stale: not cleared (the tick's budget)
  ++now_;
  for (int i = 0; i < count; ++i) {
    const auto m = inbox_.receive(received[i]);
    if (m.kind != protocol::JointInbox::Kind::kNone) handle(m, out);
  }
  if (state_ == JointState::kEnabled) {
    if (static_cast<std::int32_t>(now_ - watchdog_deadline_) > 0) {
      enter_safe_stop(FaultCode::kCommandTimeout, out);
    } else if (in.theta_dot.raw() > config_.speed_limit_rad_per_s.raw() ||
               in.theta_dot.raw() < -config_.speed_limit_rad_per_s.raw()) {
      enter_safe_stop(FaultCode::kOverSpeed, out);
    }
  }
  if (state_ == JointState::kSafeStop && elapsed(now_, safe_stop_since_, config_.brake_engage_ticks)) {
    state_ = JointState::kFault;  // the brake holds: the reaction is complete, the fault latched
  }

  switch (state_) {
    case JointState::kEnabled: {
      if (bumpless_) {  // from the torque the brake was holding, not from zero: no jolt at enable
        u_applied_ = clamp(in.tau_Nm, -config_.torque_limit_Nm, config_.torque_limit_Nm);
        bumpless_ = false;
      }
      u_applied_ = limited_command(have_command_ ? u_received_ : TorqueQ::zero());
      out.motor_torque_Nm = loop_.step(u_applied_, in.tau_Nm).tau_m_Nm;
      out.brake = false;
      break;
    }
    case JointState::kSafeStop: {
      if (hold_from_tau_) {
        u_applied_ = clamp(in.tau_Nm, -config_.torque_limit_Nm, config_.torque_limit_Nm);
        hold_from_tau_ = false;
      }
      // The last u with local damping on the motor, through the torque loop, while the brake engages.
      const TorqueQ damping = fx::mul<TorqueQ::kFracBits>(config_.safe_stop_damping_Nms_per_rad, in.theta_dot);
      out.motor_torque_Nm = loop_.step(u_applied_ - damping, in.tau_Nm).tau_m_Nm;
      out.brake = true;
      break;
    }
    default:
      out.motor_torque_Nm = TorqueQ::zero();
      out.brake = true;
      loop_.reset();
      break;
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
    emit(protocol::encode_joint_heartbeat(h, config_.joint), out);
  }
}

}  // namespace flex::fw
