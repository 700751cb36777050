// `faults`: the fault-injection table. Each entry is a short run of the robot holding its pose
// under gravity (over the simulated CAN bus unless it says otherwise), one fault injected, and
// the outcome the design promises, measured:
//   node-silent, joint-silent   the bus-faults scenarios (bus_faults.cpp), their figures
//   corrupted-burst-1ms         every frame corrupted for 1 node cycle: all rejected by the
//                               end-to-end check and counted; shorter than the boards' watchdog
//                               (3 cycles) and the node's supervision (2 states of a joint in a
//                               row): the robot keeps holding
//   corrupted-burst-5ms         5 cycles: the node misses 2 states in a row and stops every
//                               joint (the watchdogs would expire too): a safe stop
//   loss-1%, loss-10%           i.i.d. frame loss for 2 s: while the node runs the tip stays
//                               within 1 mm; two lost states of a joint in a row are a silent
//                               joint to the node, which then stops every joint safely (tip
//                               within 20 mm): no instability either way
//   delay-1 ... delay-5         transport delay of 1 to 5 node cycles (in process), a release
//                               from 3 cm: stable if the tip returns within 1 mm in 4 s; the
//                               damping design is corrected for 1 cycle only
// summary.json: "scenarios": [{"name", "expected", "measured", "passed"}], and "all_passed".
#include "fault_table.hpp"

namespace flex::scenarios {

ScenarioResult node_silent(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given);
ScenarioResult joint_silent(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given);

namespace {

nlohmann::json corrupted_burst(const robot::Robot& robot, closedloop::ClosedLoopOptions o, int cycles, Recorder& trace) {
  o.can_bus = true;
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  Hold hold(loop);
  hold.run(0.3, trace);
  loop.bus().set_fault_probabilities(0.0, 1.0);
  hold.run(cycles / robot.config.node_rate_hz, trace);
  loop.bus().set_fault_probabilities(0.0, 0.0);
  hold.run(0.7, trace);
  const int n = robot.model.n;
  const std::uint64_t rejected = board_rejections(loop, n) + loop.node_counts().total_rejected();
  const bool stopped = all_in(loop, n, protocol::JointState::kFault);
  const std::string name = "corrupted-burst-" + std::to_string(cycles) + "ms";
  const std::string measured = std::to_string(rejected) + " frames rejected; boards " + (stopped ? "in fault (safe stop)" : "enabled") +
                               "; tip moved " + fixed(hold.max_m * 1e3, 3) + " mm";
  if (cycles < 2) {
    const bool enabled = all_in(loop, n, protocol::JointState::kEnabled) && !loop.node_stats().stopped;
    return entry(name, "every corrupted frame rejected by the end-to-end check and counted; the robot keeps holding (tip within 1 mm)",
                 measured, rejected > 0 && enabled && hold.max_m <= 1e-3);
  }
  return entry(name, "frames rejected and counted; the node loses 2 states in a row: every joint in a safe stop, tip within 20 mm",
               measured, rejected > 0 && stopped && hold.max_m <= 20e-3);
}

nlohmann::json loss(const robot::Robot& robot, closedloop::ClosedLoopOptions o, double p, Recorder& trace) {
  o.can_bus = true;
  o.bus.loss_probability = p;
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  Hold hold(loop);
  double running_max_m = 0.0;
  run_for(loop, 2.0, trace, "faults", [&](closedloop::ClosedLoop& c) {
    const double d = (link_tip(c).translation() - hold.start).norm();
    hold.max_m = std::max(hold.max_m, d);
    if (!c.node_stats().stopped) running_max_m = std::max(running_max_m, d);
  });
  const auto& node = loop.node_stats();
  const std::string name = "loss-" + fixed(100 * p, 0) + "%";
  std::string measured = "lost " + std::to_string(loop.bus().stats().lost) + " frames; tip within " + fixed(running_max_m * 1e3, 3) +
                         " mm while running";
  if (node.stopped) {
    measured += "; the node stopped every joint at cycle " + std::to_string(node.stop_cycle) + " (joint " +
                std::to_string(node.stopped_for_joint) + " lost twice in a row), tip within " + fixed(hold.max_m * 1e3, 3) + " mm";
  } else {
    measured += "; no stop";
  }
  return entry(name,
               "bounded, no instability: tip within 1 mm while the node runs; a safe stop (two states of a joint lost in a row) "
               "keeps the tip within 20 mm",
               measured, running_max_m <= 1e-3 && hold.max_m <= 20e-3);
}

nlohmann::json delay(const robot::Robot& robot, closedloop::ClosedLoopOptions o, int cycles, Recorder& trace) {
  o.can_bus = false;
  o.transport_delay_cycles = cycles;
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  // Release from 3 cm: 2 s holding a set point 3 cm off in x, then the set point back at once.
  control::ImpedanceParams& params = loop.params();
  const Eigen::Vector3d target = params.desired_position_m;
  params.desired_position_m = target + Eigen::Vector3d(0.03, 0.0, 0.0);
  run_for(loop, 2.0, trace, "faults", [](closedloop::ClosedLoop&) {});
  params.desired_position_m = target;
  double max_after_m = 0.0;
  bool diverged = false;
  run_for(loop, 4.0, trace, "faults", [&](closedloop::ClosedLoop& c) {
    const double e = c.controller().pose_error.head<3>().norm();
    max_after_m = std::max(max_after_m, e);
    diverged = diverged || !std::isfinite(e) || e > 0.5;
  });
  const double final_m = loop.controller().pose_error.head<3>().norm();
  const bool stable = !diverged && final_m <= 1e-3;
  return entry("delay-" + std::to_string(cycles), "report: stable (the tip back within 1 mm of the set point 4 s after a 3 cm release) or not",
               std::string(stable ? "stable" : "unstable") + ": final error " + fixed(final_m * 1e3, 3) + " mm, largest " +
                   fixed(max_after_m * 1e3, 1) + " mm",
               cycles == 1 ? stable : true);
}

}  // namespace

ScenarioResult faults(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given) {
  ScenarioResult r{{}, Recorder(robot.model.n)};
  nlohmann::json table = nlohmann::json::array();
  {
    const ScenarioResult s = node_silent(robot, given);
    const double moved = s.summary["max_tip_displacement_m"], rest = s.summary["time_to_rest_s"],
                 after = s.summary["tip_displacement_after_resume_m"];
    table.push_back(entry("node-silent", "tip moves at most 20 mm and is at rest within 0.5 s; resumed commands move nothing (0.1 mm)",
                          "tip moved " + fixed(moved * 1e3, 3) + " mm, at rest after " + fixed(rest, 3) + " s, " +
                              fixed(after * 1e3, 4) + " mm after the resume",
                          moved <= 20e-3 && rest <= 0.5 && after <= 0.1e-3));
  }
  {
    const ScenarioResult s = joint_silent(robot, given);
    const double cycles = s.summary["detection_cycles"];
    table.push_back(entry("joint-silent", "the node stops every joint within 3 cycles of the joint's last state",
                          "stopped after " + fixed(cycles, 0) + " cycles, for joint " + std::to_string(s.summary["stopped_for_joint"].get<int>()),
                          s.summary["node_stopped"].get<bool>() && cycles >= 0 && cycles <= 3));
  }
  table.push_back(corrupted_burst(robot, given, 1, r.trace));
  table.push_back(corrupted_burst(robot, given, 5, r.trace));
  table.push_back(loss(robot, given, 0.01, r.trace));
  table.push_back(loss(robot, given, 0.10, r.trace));
  table.push_back(bus_off(robot, given, r.trace));
  table.push_back(torque_sensor_stuck(robot, given, r.trace));
  table.push_back(torque_sensor_saturated(robot, given, r.trace));
  table.push_back(torque_sensor_offset(robot, given, r.trace));
  table.push_back(encoder_jump(robot, given, r.trace));
  table.push_back(stiffness_online(robot, given, r.trace));
  int stable_up_to = 0;
  for (int d = 1; d <= 5; ++d) {
    nlohmann::json e = delay(robot, given, d, r.trace);
    if (e["measured"].get<std::string>().rfind("stable", 0) == 0 && stable_up_to == d - 1) stable_up_to = d;
    table.push_back(e);
  }
  bool all = true;
  for (const auto& e : table) all = all && e["passed"].get<bool>();
  r.summary["scenarios"] = table;
  r.summary["all_passed"] = all;
  r.summary["stable_up_to_delay_cycles"] = stable_up_to;
  r.summary["options"] = options_json(given);
  return r;
}

}  // namespace flex::scenarios
