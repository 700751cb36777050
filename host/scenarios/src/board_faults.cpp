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
// Expected for the first four: the board stops itself with its fault code within the latency its
// design gives (below), the node sees the fault in its state and stops every joint within
// kNodeReactionCycles, the tip moves at most 20 mm. For bus-off: the board's own kBusOff stop
// within a check period, the node stops every joint within 3 cycles (the board's states are
// missing), the episode counted once; after the restart every joint is enabled again and holds.
//
// Latencies, at the resolution of a board tick, from the first tick whose reading carries the
// fault (the onset) to the tick in which the board left enabled:
//   full scale, encoder, bus-off: checked every JointApp::kCheckTicks ticks, so within one check
//     period of the onset;
//   stuck, offset: the motor residual (motor_residual.hpp) follows the sensor's error e = reading
//     - true joint torque through r' = K_O (e - r) when the motor's model holds. The forecast
//     integrates that from the measured e (the plant's torque against what the board read) and
//     gives the times |r| passes the board's limit L -+ what the model leaves out (kUnmodeled):
//     the board must stop between the first and a check period after the second.
#include "fault_table.hpp"
#include "flex/protocol/value_names.hpp"

namespace flex::scenarios {

namespace {

constexpr double kFaultAt_s = 0.3, kEnd_s = 0.8, kRestartAt_s = 0.7;
constexpr double kMaxExcursion_m = 20e-3;
// What the residual's model leaves out, as a fraction of the joint's rating (closedloop::
// board_config: Coulomb friction ~0.6 %, viscous at top speed ~2 %, encoder-count noise < 1 %).
constexpr double kUnmodeled = 0.036;
// The board's emergency frame (and its state) reaches the node by its next cycle start; one
// cycle more if the transmission ends after that start.
constexpr int kNodeReactionCycles = 2;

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

// Which check finds the fault: one that looks at the reading itself (full scale, the encoder's
// step, the bus-off flag), or the motor residual.
enum class Check { kReading, kResidual };

// The motor residual's response to the sensor's error, tick by tick from the enable (as the
// board's): the first times from the fault's onset on that |r| passes the limit L - margin, L,
// L + margin (-1: not yet).
struct ResidualForecast {
  double decay = 0.0;  // exp(-K_O dt) per tick
  double limits[3] = {};
  double crossed_s[3] = {-1.0, -1.0, -1.0};
  double r = 0.0;
  void step(double error_Nm, double tick_end_s, bool after_onset) {
    r = error_Nm + (r - error_Nm) * decay;
    for (int i = 0; i < 3; ++i) {
      if (after_onset && crossed_s[i] < 0.0 && std::abs(r) > limits[i]) crossed_s[i] = tick_end_s;
    }
  }
};

struct Outcome {
  protocol::FaultCode fault = protocol::FaultCode::kNone;
  double onset_s = -1.0;       // the first tick whose reading carries the fault
  double board_stop_s = -1.0;  // the tick in which the board left enabled
  double node_stop_s = -1.0;   // the start of the node cycle in which it ordered the stop
  ResidualForecast forecast;
  double max_error_Nm = 0.0;  // the sensor's largest |error| from the onset to the board's stop
  node::NodeStats node;
  bool all_stopped = false;
  double max_excursion_m = 0.0;
};

// Runs the loop from rest to kEnd_s with the fault armed at kFaultAt_s on `joint`:
// inject(plan, onset_s) puts it into the run's fault plan, its hook writes the time of the first
// faulty reading to onset_s; contact, if any, pushes on the tip.
template <typename Inject>
Outcome run_fault(const robot::Robot& robot, closedloop::ClosedLoopOptions o, int joint, Recorder& trace, Inject&& inject,
                  sim::TipForce* contact = nullptr) {
  o.can_bus = true;
  Outcome out;
  inject(o.faults, out.onset_s);
  Arm arm(robot, robot::impedance_params(robot), o);
  closedloop::ClosedLoop& loop = arm.loop();
  if (contact != nullptr) loop.set_tip_force(contact);
  const fw::JointAppConfig board = closedloop::board_config(robot, joint - 1, loop.params(), o);
  const double tick_s = loop.tick_s(), limit_Nm = fw::TorqueQ::from_double(board.params.residual_limit_Nm).to_double();
  const double margin_Nm = kUnmodeled * robot.config.joints[static_cast<std::size_t>(joint - 1)].joint_torque_limit_Nm;
  out.forecast.decay = std::exp(-board.params.residual_bandwidth_rad_per_s * tick_s);
  out.forecast.limits[0] = limit_Nm - margin_Nm;
  out.forecast.limits[1] = limit_Nm;
  out.forecast.limits[2] = limit_Nm + margin_Nm;
  double previous_tick_s = loop.time_s();
  // Before the board's tick: its state is the previous tick's outcome; its inputs are this tick's.
  loop.set_board_tap([&](int j, const fw::JointInputs& in, const protocol::CanFrame*, int) {
    if (j != joint) return;
    const double t = loop.time_s();
    if (out.board_stop_s < 0.0 && loop.board(joint).state() != protocol::JointState::kEnabled) out.board_stop_s = previous_tick_s;
    // The forecast goes on after the stop: its later crossing bounds when the stop had to come.
    const double error = in.tau_Nm.to_double() - loop.plant().joint_torque()[joint - 1];
    out.forecast.step(error, t + tick_s, out.onset_s >= 0.0);
    if (out.onset_s >= 0.0 && out.board_stop_s < 0.0) out.max_error_Nm = std::max(out.max_error_Nm, std::abs(error));
    previous_tick_s = t;
  });
  Hold hold(arm);
  hold.run(kEnd_s, trace);
  loop.set_board_tap({});
  out.node_stop_s = hold.node_stop_s;
  out.fault = loop.board(joint).fault();
  out.node = loop.node_stats();
  out.all_stopped = all_in(loop, robot.model.n, protocol::JointState::kFault);
  out.max_excursion_m = hold.max_m;
  return out;
}

// The protocol's name of a fault code (the DBC's value table), or its number.
std::string fault_text(protocol::FaultCode f) {
  const char* name = protocol::fault_name(f);
  return name != nullptr ? name : "code " + std::to_string(static_cast<int>(f));
}

double check_period_s(const robot::Robot& robot) { return fw::JointApp::kCheckTicks / robot.config.joint_rate_hz; }

nlohmann::json board_detected(const robot::Robot& robot, const std::string& name, int joint, protocol::FaultCode expected,
                              Check check, const Outcome& r) {
  const double period_s = 1.0 / robot.config.node_rate_hz, tick_s = 1.0 / robot.config.joint_rate_hz;
  const double check_s = check_period_s(robot);
  // The window the design gives, from the onset (-1 where the forecast never got there).
  const auto since_onset = [&](double t) { return t >= 0.0 && r.onset_s >= 0.0 ? t - r.onset_s : -1.0; };
  double earliest_s = 0.0, nominal_s = 0.0, latest_s = check_s;
  if (check == Check::kResidual) {
    earliest_s = since_onset(r.forecast.crossed_s[0]);
    nominal_s = since_onset(r.forecast.crossed_s[1]);
    const double upper = since_onset(r.forecast.crossed_s[2]);
    latest_s = upper >= 0.0 ? upper + check_s : -1.0;
  }
  const double detected_s = since_onset(r.board_stop_s);
  // Half a tick: the times are tick times, sums of the loop's steps.
  const bool in_window = detected_s >= 0.0 && earliest_s >= 0.0 && latest_s >= 0.0 && detected_s >= earliest_s - 0.5 * tick_s &&
                         detected_s <= latest_s + 0.5 * tick_s;
  const double reaction_s = r.node_stop_s >= 0.0 && r.board_stop_s >= 0.0 ? r.node_stop_s - r.board_stop_s : -1.0;
  const bool node_saw = r.node.stopped && r.node.stop_reason == node::StopReason::kJointFault && r.node.stopped_for_joint == joint &&
                        r.node.joint_fault == expected && reaction_s > 0.0 &&
                        reaction_s <= kNodeReactionCycles * period_s + 0.5 * tick_s;
  const nlohmann::json figures = {{"joint", joint},
                                  {"fault_injected_at_s", kFaultAt_s},
                                  {"fault", fault_text(r.fault)},
                                  {"onset_s", r.onset_s},
                                  {"detected_after_s", detected_s},
                                  {"expected_earliest_s", earliest_s},
                                  {"expected_nominal_s", nominal_s},
                                  {"expected_latest_s", latest_s},
                                  {"sensor_error_max_Nm", r.max_error_Nm},
                                  {"node_reaction_s", reaction_s},
                                  {"node_stopped_for_joint", r.node.stopped_for_joint},
                                  {"all_stopped", r.all_stopped},
                                  {"tip_max_m", r.max_excursion_m}};
  const std::string window = "expected " + fixed(earliest_s * 1e3, 2) + " ... " + fixed(latest_s * 1e3, 2) + " ms";
  const std::string measured =
      "joint " + std::to_string(joint) + ": " + fault_text(r.fault) + " after " + fixed(detected_s * 1e3, 2) + " ms (" + window +
      (check == Check::kResidual ? ", the residual's forecast " + fixed(nominal_s * 1e3, 2) + " ms" : "") + "); node: " +
      node::describe(r.node.stop_reason) + " (joint " + std::to_string(r.node.stopped_for_joint) + ", " +
      fault_text(r.node.joint_fault) + ") " + fixed(reaction_s * 1e3, 2) + " ms after the board; every joint " +
      (r.all_stopped ? "in fault" : "NOT stopped") + "; tip moved " + fixed(r.max_excursion_m * 1e3, 3) + " mm";
  const std::string latency =
      check == Check::kResidual
          ? "when the motor residual (K_O = 50 1/s) of the sensor's measured error passes 10 % of rating -+ 3.6 % (what the "
            "model leaves out), within a check period (4 ticks) after"
          : "within one check period (4 ticks, 1.33 ms) of the fault";
  return entry(name,
               "the board stops itself (" + fault_text(expected) + ") " + latency +
                   "; the node sees it in the board's frames and stops every joint within 2 cycles; tip within 20 mm",
               measured, r.fault == expected && in_window && node_saw && r.all_stopped && r.max_excursion_m <= kMaxExcursion_m,
               figures);
}

}  // namespace

nlohmann::json torque_sensor_stuck(const robot::Robot& robot, Run& run) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  constexpr int kJoint = 2;
  double frozen = 0.0;
  model::Vector6 push = model::Vector6::Zero();
  push[2] = -60.0;
  PushFrom lean(kFaultAt_s + 0.01, push);
  const Outcome r = run_fault(
      robot, o, kJoint, trace,
      [&](closedloop::FaultPlan& plan, double& onset_s) {
        plan.torque = [&](int j, double t_s, double v) {
          if (j != kJoint || t_s < kFaultAt_s) return v;
          if (onset_s < 0.0) frozen = v, onset_s = t_s;
          return frozen;
        };
      },
      &lean);
  return board_detected(robot, "torque-sensor-stuck", kJoint, protocol::FaultCode::kTorqueSensor, Check::kResidual, r);
}

nlohmann::json torque_sensor_saturated(const robot::Robot& robot, Run& run) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  constexpr int kJoint = 2;
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::FaultPlan& plan, double& onset_s) {
    // The ADC (closedloop::PlantSide's torque reading) limits the driven input to its extreme code.
    plan.torque = [&](int j, double t_s, double v) {
      if (j != kJoint || t_s < kFaultAt_s) return v;
      if (onset_s < 0.0) onset_s = t_s;
      return 1e4;
    };
  });
  return board_detected(robot, "torque-sensor-saturated", kJoint, protocol::FaultCode::kTorqueSensor, Check::kReading, r);
}

nlohmann::json torque_sensor_offset(const robot::Robot& robot, Run& run) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  constexpr int kJoint = 2;
  const double offset_Nm = 0.4 * robot.config.joints[kJoint - 1].joint_torque_limit_Nm;
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::FaultPlan& plan, double& onset_s) {
    plan.torque = [&](int j, double t_s, double v) {
      if (j != kJoint || t_s < kFaultAt_s) return v;
      if (onset_s < 0.0) onset_s = t_s;
      return v + offset_Nm;
    };
  });
  return board_detected(robot, "torque-sensor-offset", kJoint, protocol::FaultCode::kTorqueSensor, Check::kResidual, r);
}

nlohmann::json encoder_jump(const robot::Robot& robot, Run& run) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  constexpr int kJoint = 4;
  const Outcome r = run_fault(robot, o, kJoint, trace, [&](closedloop::FaultPlan& plan, double& onset_s) {
    // Sampled after a plant step at the next tick's time: the tick that reads it.
    plan.encoder = [&](int j, double t_s, double v) {
      if (j != kJoint || t_s < kFaultAt_s) return v;
      if (onset_s < 0.0) onset_s = t_s;
      return v + 0.05;
    };
  });
  return board_detected(robot, "encoder-jump", kJoint, protocol::FaultCode::kEncoder, Check::kReading, r);
}

nlohmann::json bus_off(const robot::Robot& robot, Run& run) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  constexpr int kJoint = 3;
  o.can_bus = true;
  o.faults.bus_off.push_back({kJoint, {kFaultAt_s, kFaultAt_s + 5e-3}});
  Arm arm(robot, robot::impedance_params(robot), o);
  closedloop::ClosedLoop& loop = arm.loop();
  const double tick_s = loop.tick_s();
  double onset_s = -1.0, board_stop_s = -1.0, previous_tick_s = loop.time_s();
  loop.set_board_tap([&](int j, const fw::JointInputs& in, const protocol::CanFrame*, int) {
    if (j != kJoint) return;
    if (onset_s < 0.0 && in.bus_off) onset_s = loop.time_s();
    if (board_stop_s < 0.0 && loop.board(kJoint).state() != protocol::JointState::kEnabled) board_stop_s = previous_tick_s;
    previous_tick_s = loop.time_s();
  });
  Hold hold(arm);
  hold.run(kFaultAt_s, trace);
  const std::uint64_t onset_cycle = loop.node_stats().cycles;
  hold.run(kRestartAt_s - kFaultAt_s, trace);
  loop.set_board_tap({});
  const node::NodeStats stopped = loop.node_stats();
  const protocol::FaultCode fault = loop.board(kJoint).fault();
  const int n = robot.model.n;
  const bool all_stopped = all_in(loop, n, protocol::JointState::kFault);
  const bool restarted = arm.restart();
  Hold after(arm);
  after.run(kEnd_s - kRestartAt_s, trace);
  const bool running = loop.node().phase() == node::NodePhase::kRunning && all_in(loop, n, protocol::JointState::kEnabled);
  const std::uint32_t count = loop.board(kJoint).bus_off_count();
  const double board_after_s = board_stop_s >= 0.0 && onset_s >= 0.0 ? board_stop_s - onset_s : -1.0;
  // The node's cycles from the bus-off's start (at a cycle start: the board's last state went out
  // in the cycle before) to its stop, as joint-silent counts them; and the time.
  const double node_cycles =
      stopped.stopped && stopped.stop_cycle >= onset_cycle ? static_cast<double>(stopped.stop_cycle - onset_cycle) : -1.0;
  const double node_after_s = hold.node_stop_s >= 0.0 && onset_s >= 0.0 ? hold.node_stop_s - onset_s : -1.0;
  const bool board_in_time = board_after_s >= 0.0 && board_after_s <= check_period_s(robot) + 0.5 * tick_s;
  const bool node_in_time = stopped.stopped && stopped.stop_reason == node::StopReason::kMissingStates &&
                            stopped.stopped_for_joint == kJoint && node_cycles >= 1.0 && node_cycles <= kSupervisionCycles &&
                            node_after_s >= 0.0;
  const nlohmann::json figures = {{"joint", kJoint},
                                  {"fault_injected_at_s", kFaultAt_s},
                                  {"fault", fault_text(fault)},
                                  {"onset_s", onset_s},
                                  {"board_detected_after_s", board_after_s},
                                  {"node_stop_after_cycles", node_cycles},
                                  {"node_stop_after_s", node_after_s},
                                  {"bus_off_count", count},
                                  {"all_stopped", all_stopped},
                                  {"tip_max_m", hold.max_m},
                                  {"running_after_restart", running},
                                  {"tip_max_after_restart_m", after.max_m}};
  const std::string measured =
      "joint " + std::to_string(kJoint) + ": " + fault_text(fault) + " after " + fixed(board_after_s * 1e3, 2) +
      " ms, bus-off counted " + std::to_string(count) + "; node: " + node::describe(stopped.stop_reason) + " (joint " +
      std::to_string(stopped.stopped_for_joint) + ") in cycle " + fixed(node_cycles, 0) + " of the bus-off (" +
      fixed(node_after_s * 1e3, 0) + " ms after it began), every joint " +
      (all_stopped ? "in fault" : "NOT stopped") + "; tip moved " + fixed(hold.max_m * 1e3, 3) + " mm; after the restart " +
      (running ? "every joint enabled" : "NOT running") + ", tip within " + fixed(after.max_m * 1e3, 3) + " mm";
  return entry("bus-off",
               "the board stops itself (bus-off) within one check period (4 ticks, 1.33 ms), the node stops every joint "
               "(the joint's states missing) within 3 cycles of the bus-off, the episode is counted once; after a restart "
               "every joint is enabled and holds (tip within 20 mm)",
               measured,
               fault == protocol::FaultCode::kBusOff && board_in_time && node_in_time && count == 1 && all_stopped && restarted &&
                   running && hold.max_m <= kMaxExcursion_m && after.max_m <= kMaxExcursion_m,
               figures);
}

}  // namespace flex::scenarios
