#include "flex/firmware/joint_control.hpp"

namespace flex::fw {

namespace {

using protocol::FaultCode;
using protocol::JointState;

bool elapsed(std::uint32_t now, std::uint32_t since, std::uint32_t ticks) { return now - since >= ticks; }

}  // namespace

void JointControl::reset(const JointAppConfig& config, const TorqueLoopCoefficients& loop, const MotorResidualCoefficients& residual,
                         const BoardLimits& limits) {
  watchdog_ticks_ = config.watchdog_ticks;
  brake_engage_ticks_ = config.brake_engage_ticks;
  take_limits(limits);
  machine_.reset();
  loop_ = TorqueLoop(loop);
  supervisor_.reset(limits.checks, residual);
  scope_.reset();
  command_seen_ = requests_applied_ = coefficients_refused_ = 0;
}

void JointControl::enter_safe_stop(FaultCode why, BoardChannels& ch) {
  machine_.enter_safe_stop(why);
  ControlEvent e;
  e.kind = ControlEvent::Kind::kEmergency;
  e.fault = why;
  e.state = machine_.state;
  ch.events.push(e);  // a full queue counts the lost frame
}

void JointControl::apply(const ControlRequest& r, BoardChannels& ch) {
  StateMachine& m = machine_;
  const JointState next = after_request(m.state, r.kind);
  switch (r.kind) {
    case RequestKind::kVersionMismatch:
      if (next != m.state) enter_safe_stop(FaultCode::kVersionMismatch, ch);
      break;
    case RequestKind::kStop:
      if (next != m.state) enter_safe_stop(FaultCode::kNodeRequest, ch);
      break;
    case RequestKind::kEnable:
      if (next != m.state) {
        m.feed_watchdog(watchdog_ticks_);  // armed at enable
        m.bumpless = true;  // u starts from the torque the joint carries now; the loop is at rest (reset every tick not enabled)
      }
      m.state = next;
      break;
    case RequestKind::kReset:
      if (next != m.state) m.fault = FaultCode::kNone;
      m.state = next;
      break;
    case RequestKind::kNodeAlive:
    case RequestKind::kDisable:
      m.state = next;
      break;
    case RequestKind::kCoefficients:
      if (accepts_parameters(m.state)) {
        const CommittedSet& set = ch.committed;
        loop_.set_coefficients(set.loop);
        supervisor_.set_limits(set.limits.checks, set.residual);
        take_limits(set.limits);
      } else {
        ++coefficients_refused_;
      }
      break;
    case RequestKind::kScopeArm:
      scope_.arm(r.trigger, r.scope_ticks);
      ch.events.push(scope_.status());
      break;
    case RequestKind::kScopeAbort:
      scope_.abort();
      ch.events.push(scope_.status());
      break;
  }
}

// The latest command, once every request posted before it has been applied; only a board that
// is neither stopping nor latched keeps it, and only while enabled does it feed the watchdog.
void JointControl::take_command(BoardChannels& ch) {
  const std::uint32_t s = ch.command.sequence();
  if (s == command_seen_) return;
  const Command& c = ch.command.at(s);
  if (static_cast<std::int32_t>(c.after_requests - requests_applied_) > 0) return;  // its requests first
  command_seen_ = s;
  if (machine_.stopped()) return;  // nothing is kept until a reset
  machine_.u_received = c.u_Nm;
  machine_.have_command = true;
  if (machine_.state == JointState::kEnabled) machine_.feed_watchdog(watchdog_ticks_);  // only valid commands feed it
}

TorqueQ JointControl::loop_step(TorqueQ u, TorqueQ tau, bool entering, BoardChannels& ch) {
  if (scope_.triggers(entering, machine_.state)) {
    scope_.start(loop_.estimator_state());
    ch.events.push(scope_.status());
  }
  const TorqueQ tau_m = loop_.step(u, tau).tau_m_Nm;
  if (scope_.record(tau, u, tau_m)) ch.events.push(scope_.status());
  return tau_m;
}

MotorOutputs JointControl::tick(const JointInputs& in, BoardChannels& ch) {
  StateMachine& m = machine_;
  ++m.now;
  if (const ControlRequest* r = ch.requests.front()) {  // one a tick: the interrupt's budget
    apply(*r, ch);
    ch.requests.pop();
    ++requests_applied_;
  }
  take_command(ch);
  // Supervision every kCheckTicks ticks: bus-off, over-speed and the sensors. A bus-off lasts at
  // least its recovery (128 x 11 recessive bits, 1.4 ms at 1 Mbit/s), longer than the 4 ticks
  // (1.33 ms at 3 kHz) between checks.
  const bool check_now = Supervisor::check_due(m.now);
  if (check_now) supervisor_.track_bus_off(in.bus_off);
  if (m.state == JointState::kEnabled) {
    if (m.watchdog_expired()) {
      enter_safe_stop(FaultCode::kCommandTimeout, ch);
    } else if (m.bumpless) {
      supervisor_.start(in, m.now);
    } else if (check_now) {
      const FaultCode f = supervisor_.check(in, m.now);
      if (f != FaultCode::kNone) enter_safe_stop(f, ch);
    }
  }
  if (m.state == JointState::kSafeStop && elapsed(m.now, m.safe_stop_since, brake_engage_ticks_)) {
    m.state = JointState::kFault;  // the brake holds: the reaction is complete, the fault latched
  }

  MotorOutputs out;
  switch (m.state) {  // every state sets the motor torque and the brake
    case JointState::kEnabled: {
      if (m.bumpless) m.u_applied = fx::clamp(in.tau_Nm, -torque_limit_Nm_, torque_limit_Nm_);  // from the torque the brake held: no jolt
      const bool entering = m.bumpless;
      m.bumpless = false;
      const TorqueQ u = m.have_command ? m.u_received : TorqueQ::zero();  // within +-torque_limit (clamped on receipt)
      m.u_applied = fx::clamp(u, m.u_applied - torque_step_limit_Nm_, m.u_applied + torque_step_limit_Nm_);
      out.motor_torque_Nm = loop_step(m.u_applied, in.tau_Nm, entering, ch);
      supervisor_.accumulate(out.motor_torque_Nm, in.tau_Nm);  // what acts on the motor until the next tick
      out.brake = false;
      break;
    }
    case JointState::kSafeStop: {
      const bool entering = m.hold_from_tau;
      if (m.hold_from_tau) {
        m.u_applied = fx::clamp(in.tau_Nm, -torque_limit_Nm_, torque_limit_Nm_);
        m.hold_from_tau = false;
      }
      // The torque measured at the stop, with local damping on the motor, through the torque loop, while the brake engages.
      const TorqueQ damping = damping_torque(safe_stop_damping_, in.theta_dot);
      out.motor_torque_Nm = loop_step(m.u_applied - damping, in.tau_Nm, entering, ch);
      out.brake = true;
      break;
    }
    default:
      loop_.reset();  // every tick the motor is off: an enable starts the loop (and its tau' estimator) from rest
      if (scope_.stop()) ch.events.push(scope_.status());  // the loop stopped: the capture ends here
      break;
  }

  ch.telemetry.update([&](Telemetry& t) {
    t.tick = m.now;
    t.sample = in;
    t.state = m.state;
    t.fault = m.fault;
    t.requests_applied = requests_applied_;
    t.coefficients_refused = coefficients_refused_;
    if (scope_.phase() != ScopeRecorder::Phase::kIdle || t.scope_phase != ScopeRecorder::Phase::kIdle) {  // an idle scope: nothing new
      t.scope_phase = scope_.phase();
      t.scope_captured = scope_.captured();
      t.scope_start = scope_.start_state();
    }
  });
  return out;
}

}  // namespace flex::fw
