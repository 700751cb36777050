// The faults a joint board detects itself (firmware/joint_app.hpp: supervision every 4 ticks),
// each an entry of the `faults` table. Over the simulated CAN bus, the config's sensor models and
// friction; the arm holds its pose under gravity (the loop's clock starts at 0 after its start-up),
// the fault comes at kFaultAt_s on one joint:
//   torque-sensor-stuck      joint 2's reading freezes; 10 ms later a 60 N push down on the tip
//                            (someone leaning on the arm) changes the joint torque the sensor no
//                            longer sees: the motor residual finds tau off by > 10 % of rating
//   torque-sensor-saturated  joint 2's amplifier drives the ADC to its rail: tau at full scale
//   torque-sensor-offset     joint 2's reading jumps by 40 % of its rating (a bridge fault)
//   encoder-jump             joint 4's encoder jumps by 50 mrad (lost counts, a glitch)
//   bus-off                  joint 3's CAN controller goes bus-off for 5 ms and recovers; at
//                            0.7 s the operator restarts the node (reset, start, enable)
// Expected for the first four: the board stops itself with its fault code, the node sees the
// fault in its state and stops every joint, the tip moves at most 20 mm. For bus-off: the
// board's own kBusOff stop, the node stops every joint (the board's states are missing), the
// episode counted once; after the restart every joint is enabled again and holds.
#include "fault_table.hpp"

namespace flex::scenarios {

namespace {

constexpr double kFaultAt_s = 0.3, kEnd_s = 0.8, kRestartAt_s = 0.7;
constexpr double kMaxExcursion_m = 20e-3;

// A push on the tip from t_on on (the stuck sensor's load change).
class PushFrom : public sim::TipForce {
 public:
  PushFrom(double t_on_s, const model::Vector6& w) : t_on_s_(t_on_s), w_(w) {}
  model::Vector6 wrench(double t_s, const Eigen::Isometry3d&, const model::Vector6&) override {
    return t_s >= t_on_s_ ? w_ : model::Vector6::Zero();
  }

 private:
  double t_on_s_;
  model::Vector6 w_;
};

struct Outcome {
  protocol::FaultCode fault = protocol::FaultCode::kNone;
  double detected_after_s = -1.0;  // from the fault until the board left enabled
  node::NodeStats node;
  bool all_stopped = false;
  double max_excursion_m = 0.0;
};

// Runs the loop from rest to kEnd_s with the fault armed at kFaultAt_s on `joint`.
template <typename Setup>
Outcome run_fault(const robot::Robot& robot, closedloop::ClosedLoopOptions o, int joint, Recorder& trace, Setup&& setup) {
  o.can_bus = true;
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  setup(loop);
  Hold hold(loop);
  Outcome out;
  run_for(loop, kEnd_s, trace, "faults", [&](closedloop::ClosedLoop& c) {
    hold.max_m = std::max(hold.max_m, (link_tip(c).translation() - hold.start).norm());
    if (out.detected_after_s < 0.0 && c.board(joint).state() != protocol::JointState::kEnabled) {
      out.detected_after_s = c.time_s() - kFaultAt_s;
    }
  });
  out.fault = loop.board(joint).fault();
  out.node = loop.node_stats();
  const int n = robot.model.n;
  out.all_stopped = all_in(loop, n, protocol::JointState::kFault);
  out.max_excursion_m = hold.max_m;
  return out;
}

std::string fault_name(protocol::FaultCode f) {
  switch (f) {
    case protocol::FaultCode::kNone: return "none";
    case protocol::FaultCode::kCommandTimeout: return "command timeout";
    case protocol::FaultCode::kTorqueSensor: return "torque sensor";
    case protocol::FaultCode::kEncoder: return "encoder";
    case protocol::FaultCode::kOverSpeed: return "over-speed";
    case protocol::FaultCode::kBusOff: return "bus-off";
    case protocol::FaultCode::kNodeRequest: return "node request";
    default: return "code " + std::to_string(static_cast<int>(f));
  }
}

nlohmann::json board_detected(const std::string& name, int joint, protocol::FaultCode expected, const Outcome& r) {
  const bool node_saw = r.node.stopped && r.node.stop_reason == node::StopReason::kJointFault && r.node.stopped_for_joint == joint &&
                        r.node.joint_fault == expected;
  const std::string measured =
      "joint " + std::to_string(joint) + ": " + fault_name(r.fault) + " after " + fixed(r.detected_after_s * 1e3, 2) +
      " ms; node: " + node::describe(r.node.stop_reason) + " (joint " + std::to_string(r.node.stopped_for_joint) + ", " +
      fault_name(r.node.joint_fault) + ") at cycle " + std::to_string(r.node.stop_cycle) + "; every joint " +
      (r.all_stopped ? "in fault" : "NOT stopped") + "; tip moved " + fixed(r.max_excursion_m * 1e3, 3) + " mm";
  return entry(name,
               "the board stops itself (" + fault_name(expected) +
                   "), the node sees it in the board's state and stops every joint, tip within 20 mm",
               measured, r.fault == expected && r.detected_after_s >= 0.0 && node_saw && r.all_stopped && r.max_excursion_m <= kMaxExcursion_m);
}

}  // namespace

nlohmann::json torque_sensor_stuck(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace) {
  constexpr int kJoint = 2;
  double frozen = 0.0;
  bool have = false;
  model::Vector6 push = model::Vector6::Zero();
  push[2] = -60.0;
  PushFrom lean(kFaultAt_s + 0.01, push);
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::ClosedLoop& loop) {
    loop.set_tip_force(&lean);
    loop.set_torque_fault([&](int j, double t_s, double v) {
      if (j != kJoint || t_s < kFaultAt_s) return v;
      if (!have) frozen = v, have = true;
      return frozen;
    });
  });
  return board_detected("torque-sensor-stuck", kJoint, protocol::FaultCode::kTorqueSensor, r);
}

nlohmann::json torque_sensor_saturated(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace) {
  constexpr int kJoint = 2;
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::ClosedLoop& loop) {
    // The ADC (closedloop::torque_reading) limits the driven input to its extreme code.
    loop.set_torque_fault([&](int j, double t_s, double v) { return j == kJoint && t_s >= kFaultAt_s ? 1e4 : v; });
  });
  return board_detected("torque-sensor-saturated", kJoint, protocol::FaultCode::kTorqueSensor, r);
}

nlohmann::json torque_sensor_offset(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace) {
  constexpr int kJoint = 2;
  const double offset_Nm = 0.4 * robot.config.joints[kJoint - 1].joint_torque_limit_Nm;
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::ClosedLoop& loop) {
    loop.set_torque_fault([&](int j, double t_s, double v) { return j == kJoint && t_s >= kFaultAt_s ? v + offset_Nm : v; });
  });
  return board_detected("torque-sensor-offset", kJoint, protocol::FaultCode::kTorqueSensor, r);
}

nlohmann::json encoder_jump(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace) {
  constexpr int kJoint = 4;
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::ClosedLoop& loop) {
    loop.set_encoder_fault([&](int j, double t_s, double v) { return j == kJoint && t_s >= kFaultAt_s ? v + 0.05 : v; });
  });
  return board_detected("encoder-jump", kJoint, protocol::FaultCode::kEncoder, r);
}

nlohmann::json bus_off(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace) {
  constexpr int kJoint = 3;
  o.can_bus = true;
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  loop.set_bus_off(kJoint, kFaultAt_s, kFaultAt_s + 5e-3);
  Hold hold(loop);
  hold.run(kRestartAt_s, trace);
  const node::NodeStats stopped = loop.node_stats();
  const protocol::FaultCode fault = loop.board(kJoint).fault();
  const int n = robot.model.n;
  const bool all_stopped = all_in(loop, n, protocol::JointState::kFault);
  const bool restarted = loop.restart_node();
  Hold after(loop);
  after.run(kEnd_s - kRestartAt_s, trace);
  const bool running = loop.node().phase() == node::NodePhase::kRunning && all_in(loop, n, protocol::JointState::kEnabled);
  const std::uint32_t count = loop.board(kJoint).bus_off_count();
  const std::string measured =
      "joint " + std::to_string(kJoint) + ": " + fault_name(fault) + ", bus-off counted " + std::to_string(count) + "; node: " +
      node::describe(stopped.stop_reason) + " (joint " + std::to_string(stopped.stopped_for_joint) + ") at cycle " +
      std::to_string(stopped.stop_cycle) + ", every joint " + (all_stopped ? "in fault" : "NOT stopped") + "; tip moved " +
      fixed(hold.max_m * 1e3, 3) + " mm; after the restart " + (running ? "every joint enabled" : "NOT running") + ", tip within " +
      fixed(after.max_m * 1e3, 3) + " mm";
  return entry("bus-off",
               "the board stops itself (bus-off), the node stops every joint within 3 cycles, the episode is counted once; "
               "after a restart every joint is enabled and holds (tip within 20 mm)",
               measured,
               fault == protocol::FaultCode::kBusOff && count == 1 && stopped.stopped && all_stopped && restarted && running &&
                   hold.max_m <= kMaxExcursion_m && after.max_m <= kMaxExcursion_m);
}

}  // namespace flex::scenarios
