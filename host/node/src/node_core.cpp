#include "flex/node/node_core.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace flex::node {

namespace {

BoardConfigOptions with_joints(BoardConfigOptions o, int joints) {
  o.joints = std::clamp(joints, 1, protocol::kMaxJoints);
  return o;
}

}  // namespace

NodeCore::NodeCore(const NodeCoreOptions& options)
    : options_(options), inbox_(std::clamp(options.joints, 1, protocol::kMaxJoints), !options.fd),
      phase_(options.configure_boards ? NodePhase::kConfiguring : NodePhase::kStarting),
      configurator_(with_joints(options.board_params, options.joints)) {
  if (options.joints < 1 || options.joints > protocol::kMaxJoints) {
    throw std::invalid_argument("node: the protocol carries 1 to " + std::to_string(protocol::kMaxJoints) + " joints, not " +
                                std::to_string(options.joints));
  }
  if (options.missing_limit < 1 || options.heartbeat_cycles < 1) {
    throw std::invalid_argument("node: missing_limit and heartbeat_cycles must be at least 1");
  }
  for (model::VectorJ* v : {&theta_, &theta_dot_, &tau_, &idle_u_, &u_}) v->setZero(options.joints);
}

const char* describe(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "none";
    case StopReason::kMissingStates: return "a joint's states missing";
    case StopReason::kJointFault: return "a joint reported a fault";
    case StopReason::kLawFailed: return "the control law failed";
    case StopReason::kConfiguration: return "a board's configuration failed";
    case StopReason::kLawThrew: return "the control law threw an exception";
    case StopReason::kLawNotFinite: return "the control law returned a torque that is not finite";
    case StopReason::kLawOverran: return "the control law overran its time budget";
  }
  return "unknown";
}

bool NodeCore::all_reported() const {
  return std::all_of(reported_, reported_ + options_.joints, [](bool r) { return r; });
}

bool NodeCore::restart() {
  // A board whose configuration failed is not started by a reset: the robot's set must be fixed.
  if (phase_ != NodePhase::kStopped || !enabled_) return false;
  if (!send_control(protocol::ControlCommand::kReset, 0)) return false;
  for (int j = 0; j < options_.joints; ++j) {
    reported_[j] = false;
    missing_[j] = 0;
  }
  phase_ = NodePhase::kStarting;
  ++stats_.restarts;
  return true;
}

void NodeCore::push(const protocol::CanFrame& f, Output& out) {
  if (out.count < kMaxFramesPerCycle) out.frames[out.count++] = f;
}

void NodeCore::push_heartbeat(Output& out) {
  protocol::HeartbeatMsg hb;
  hb.state = phase_ == NodePhase::kStopped ? protocol::JointState::kFault : protocol::JointState::kEnabled;
  hb.counter = heartbeat_counter_++;
  push(protocol::encode_node_heartbeat(hb), out);
}

void NodeCore::push_command(const model::VectorJ& u, Output& out) {
  protocol::CommandMsg cmd;
  cmd.counter = command_counter_++;
  for (int j = 0; j < options_.joints; ++j) cmd.u[j] = protocol::TorqueWire::from_double(u[j]);
  if (options_.fd) {
    push(protocol::encode_command(cmd), out);
  } else {
    for (int g = 1; g <= (options_.joints + 2) / 3; ++g) push(protocol::encode_command_part(cmd, g), out);
  }
  ++stats_.commands_sent;
}

// u = 0: not applied by boards that are not enabled; not counted as a control command.
void NodeCore::push_idle_command(Output& out) {
  push_command(idle_u_, out);
  --stats_.commands_sent;
}

void NodeCore::push_control(protocol::ControlCommand c, int target, Output& out) {
  push(protocol::encode_control({static_cast<std::uint8_t>(target), c, control_counter_++}), out);
}

bool NodeCore::send_control(protocol::ControlCommand command, int target) {
  if (pending_count_ >= kMaxPendingControls) return false;
  pending_[pending_count_++] = {static_cast<std::uint8_t>(target), command, 0};
  return true;
}

void NodeCore::ingest(const protocol::CanFrame* rx, int count, bool* seen) {
  for (int i = 0; i < count; ++i) {
    const auto m = inbox_.receive(rx[i]);
    if (phase_ == NodePhase::kConfiguring) configurator_.take(m);
    if (m.kind != protocol::NodeInbox::Kind::kState) continue;
    const int j = m.joint - 1;
    theta_[j] = m.state.theta.to_double();
    theta_dot_[j] = m.state.theta_dot.to_double();
    tau_[j] = m.state.tau.to_double();
    joint_state_[j] = m.state.state;
    joint_fault_[j] = m.state.fault;
    seen[j] = true;
    // Starting, a joint counts as reported once it is ready (after a restart its reset must
    // have been applied: a state still in fault does not count).
    if (phase_ != NodePhase::kStarting || m.state.state == protocol::JointState::kReady) reported_[j] = true;
    ++stats_.states_received;
  }
}

void NodeCore::cycle(const model::Model& model, const control::ImpedanceParams& params,
                     control::ControllerData& controller, const protocol::CanFrame* rx, int count, Output& out) {
  ImpedanceLaw law(model, params, controller);
  cycle(law, rx, count, out);
}

StopReason NodeCore::run_law(ControlLaw& law, std::uint64_t cycle) {
  const RobotState state{theta_, theta_dot_, tau_, cycle, static_cast<double>(cycle) * period_s_};
  LawStatus status = LawStatus::kFailed;
  try {
    status = law.compute(state, u_);
  } catch (...) {  // a user's law: whatever it throws stops the arm, nothing escapes the cycle
    return StopReason::kLawThrew;
  }
  if (status == LawStatus::kOverran) return StopReason::kLawOverran;
  if (status != LawStatus::kOk) return StopReason::kLawFailed;
  if (u_.size() != options_.joints || !u_.allFinite()) return StopReason::kLawNotFinite;
  return StopReason::kNone;
}

void NodeCore::cycle(ControlLaw& law, const protocol::CanFrame* rx, int count, Output& out) {
  bool seen[protocol::kMaxJoints] = {};
  ingest(rx, count, seen);
  if (phase_ == NodePhase::kFinished) return;
  if (phase_ == NodePhase::kConfiguring) return configure_cycle(out);
  if (phase_ == NodePhase::kStopped && !enabled_) {
    if (!silent_ && options_.pace_when_stopped) push_idle_command(out);  // nothing was started: nothing to supervise
    return;
  }
  const auto flush_controls = [&] {
    for (int i = 0; i < pending_count_; ++i) push_control(pending_[i].command, pending_[i].target, out);
    pending_count_ = 0;
  };
  if (phase_ == NodePhase::kStarting) {
    ++stats_.starting_cycles;
    if (silent_) return;
    flush_controls();
    push_heartbeat(out);
    if (!all_reported()) {
      push_idle_command(out);
      return;
    }
    const StopReason law_stop = run_law(law, 0);
    if (law_stop != StopReason::kNone) {
      push_idle_command(out);  // no law yet: stay starting, the boards stay ready
      if (law_stop != StopReason::kLawFailed) {  // a law that threw, overran or gave no number: nothing is enabled
        stats_.stop_reason = law_stop;
        phase_ = NodePhase::kStopped;
      }
      return;
    }
    push_command(u_, out);
    push_control(protocol::ControlCommand::kEnable, 0, out);
    enabled_ = true;
    phase_ = NodePhase::kRunning;
    const std::uint64_t starting = stats_.starting_cycles, restarts = stats_.restarts;
    stats_ = {};
    stats_.starting_cycles = starting;
    stats_.restarts = restarts;
    return;
  }
  ++stats_.cycles;
  bool stop_now = false;
  const auto stop_for = [&](int joint, StopReason why) {  // the first reason of the cycle counts
    if (stop_now) return;
    stop_now = true;
    stats_.stopped_for_joint = joint;
    stats_.stop_reason = why;
  };
  if (stats_.cycles > 1) {  // the first cycle follows start-up: no state is due yet
    for (int j = 0; j < options_.joints; ++j) {
      missing_[j] = seen[j] ? 0 : missing_[j] + 1;
      if (!seen[j]) ++stats_.states_missing;
      stats_.max_consecutive_missing = std::max(stats_.max_consecutive_missing, missing_[j]);
      if (missing_[j] >= options_.missing_limit && !stats_.stopped) stop_for(j + 1, StopReason::kMissingStates);
      const bool joint_stopped = joint_state_[j] == protocol::JointState::kSafeStop || joint_state_[j] == protocol::JointState::kFault;
      if (seen[j] && joint_stopped && phase_ == NodePhase::kRunning && !stop_now) {
        stop_for(j + 1, StopReason::kJointFault);
        stats_.joint_fault = joint_fault_[j];
      }
    }
  }
  if (silent_) return;
  flush_controls();
  if (stats_.cycles % options_.heartbeat_cycles == 0) push_heartbeat(out);
  if (phase_ == NodePhase::kRunning && !stop_now) {
    const StopReason law_stop = run_law(law, stats_.cycles);
    if (law_stop != StopReason::kNone) {
      stop_for(0, law_stop);
    } else {
      push_command(u_, out);
    }
  }
  if (stop_now) {  // every joint to its safe state; the node goes quiet
    push_control(protocol::ControlCommand::kStop, 0, out);
    stats_.stopped = true;
    stats_.stop_cycle = stats_.cycles;
    phase_ = NodePhase::kStopped;
  }
  if (phase_ == NodePhase::kStopped && options_.pace_when_stopped) {
    push_idle_command(out);
  }
}

void NodeCore::configure_cycle(Output& out) {
  ++stats_.starting_cycles;
  if (silent_) return;
  constexpr int kCommandFrames = 3;  // the idle command: one FD frame or three classic parts
  out.count += configurator_.requests(stats_.starting_cycles, out.frames + out.count, kMaxFramesPerCycle - out.count - kCommandFrames);
  push_idle_command(out);
  if (configurator_.failed()) {
    stats_.stop_reason = StopReason::kConfiguration;
    stats_.stopped_for_joint = configurator_.result().joint;
    stats_.config = configurator_.result();
    phase_ = NodePhase::kStopped;
  } else if (configurator_.done()) {
    phase_ = NodePhase::kStarting;
  }
}

void NodeCore::finish(Output& out) {
  if (phase_ == NodePhase::kFinished) return;
  if (!silent_) {
    push_control(protocol::ControlCommand::kDisable, 0, out);
    push_idle_command(out);
  }
  phase_ = NodePhase::kFinished;
}

}  // namespace flex::node
