// The robot over the simulated CAN bus when a tier fails (issue: the joint board keeps the joint
// safe on its own):
//   node-silent   the arm holds its pose under gravity; at 1 s the node stops sending (the boards'
//                 watchdogs fire, each board holds its last u with local damping while its brake
//                 engages, then latches kCommandTimeout); at 2 s the node sends commands again: nothing
//                 may move until a reset and an enable.
//   joint-silent  at 1 s joint 3 stops sending its state; the node must notice within 3 cycles and
//                 order every joint to a safe stop.
// Figures: the largest link-side tip displacement after the failure, the time until the tip is at
// rest (speed below 1 mm/s from then on), the boards' states and faults, and the displacement after
// the node resumes (node-silent) or the cycles to detection (joint-silent; negative: the node
// stopped before the failure, null: it never stopped).
#include "fault_table.hpp"
#include "flex/protocol/value_names.hpp"

namespace flex::scenarios {

namespace {

constexpr double kFailAt_s = 1.0, kResumeAt_s = 2.0, kEnd_s = 3.0;
constexpr double kRestSpeed_m_per_s = 1e-3;

struct Motion {
  double max_displacement_m = 0.0;
  double rest_after_s = 0.0;  // from the failure until the tip stays below kRestSpeed
};

Motion motion_after(const Recorder& trace, double from_s, double to_s) {
  const std::size_t t = trace.column("t_s"), x = trace.column("x"), y = trace.column("y"), z = trace.column("z");
  Motion m;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  bool have_p0 = false;
  double moving_until = from_s;
  for (std::size_t k = 1; k < trace.rows(); ++k) {
    const double tk = trace.at(k, t);
    if (tk < from_s || tk > to_s) continue;
    const Eigen::Vector3d p(trace.at(k, x), trace.at(k, y), trace.at(k, z));
    if (!have_p0) {
      p0 = p;
      have_p0 = true;
    }
    m.max_displacement_m = std::max(m.max_displacement_m, (p - p0).norm());
    const Eigen::Vector3d prev(trace.at(k - 1, x), trace.at(k - 1, y), trace.at(k - 1, z));
    const double speed = (p - prev).norm() / (tk - trace.at(k - 1, t));
    if (speed >= kRestSpeed_m_per_s) moving_until = tk;
  }
  m.rest_after_s = moving_until - from_s;
  return m;
}

nlohmann::json boards_json(const closedloop::ClosedLoop& loop, int n) {
  nlohmann::json boards = nlohmann::json::array();
  for (int j = 1; j <= n; ++j) {
    const auto& b = loop.board(j);
    const char* state = protocol::state_name(b.state());
    const char* fault = protocol::fault_name(b.fault());
    boards.push_back({{"joint", j}, {"state", static_cast<int>(b.state())}, {"state_name", state ? state : "?"},
                      {"fault", static_cast<int>(b.fault())}, {"fault_name", fault ? fault : "?"},
                      {"frames_rejected", b.counts().total_rejected()}});
  }
  return boards;
}

closedloop::ClosedLoopOptions over_can(const closedloop::ClosedLoopOptions& given) {
  closedloop::ClosedLoopOptions o = given;
  o.can_bus = true;
  return o;
}

}  // namespace

void node_silent_run(const robot::Robot& robot, Run& run, nlohmann::json& summary) {
  closedloop::ClosedLoopOptions options = over_can(run.options);
  options.faults.node_silent.push_back({kFailAt_s, kResumeAt_s});  // then commands flow again (no reset, no enable)
  Arm arm(robot, robot::impedance_params(robot), options);
  closedloop::ClosedLoop& loop = arm.loop();
  Recorder& trace = run.trace;
  trace.record(loop, loop.energy().total());
  run_for(arm, kResumeAt_s, trace, "node-silent", [](closedloop::ClosedLoop&) {});
  const nlohmann::json boards_after_failure = boards_json(loop, robot.model.n);
  run_for(arm, kEnd_s - kResumeAt_s, trace, "node-silent", [](closedloop::ClosedLoop&) {});
  const Motion failure = motion_after(trace, kFailAt_s, kResumeAt_s);
  const Motion resumed = motion_after(trace, kResumeAt_s, kEnd_s);
  summary["max_tip_displacement_m"] = failure.max_displacement_m;
  summary["time_to_rest_s"] = failure.rest_after_s;
  summary["tip_displacement_after_resume_m"] = resumed.max_displacement_m;
  summary["boards_after_failure"] = boards_after_failure;
  summary["boards_at_end"] = boards_json(loop, robot.model.n);
  summary["node"] = {{"commands_sent", loop.node_stats().commands_sent}, {"stopped", loop.node_stats().stopped}};
  run.fault_injected_at_s = kFailAt_s;
  summary["timeline_s"] = {{"node_silent_from", kFailAt_s}, {"node_resumes_at", kResumeAt_s}, {"end", kEnd_s}};
  summary["rest_speed_m_per_s"] = kRestSpeed_m_per_s;
  summary["options"] = options_json(options);
}

void joint_silent_run(const robot::Robot& robot, Run& run, nlohmann::json& summary) {
  closedloop::ClosedLoopOptions options = over_can(run.options);
  const int silent_joint = std::min(3, robot.model.n);
  options.faults.joint_silent.push_back({silent_joint, {kFailAt_s}});
  Arm arm(robot, robot::impedance_params(robot), options);
  closedloop::ClosedLoop& loop = arm.loop();
  Recorder& trace = run.trace;
  trace.record(loop, loop.energy().total());
  run_for(arm, kFailAt_s, trace, "joint-silent", [](closedloop::ClosedLoop&) {});
  const std::uint64_t failed_cycle = loop.node_stats().cycles;
  run_for(arm, kEnd_s - kFailAt_s, trace, "joint-silent", [](closedloop::ClosedLoop&) {});
  const Motion failure = motion_after(trace, kFailAt_s, kEnd_s);
  const auto& node = loop.node_stats();
  summary["silent_joint"] = silent_joint;
  run.fault_injected_at_s = kFailAt_s;
  summary["node_stopped"] = node.stopped;
  summary["stopped_for_joint"] = node.stopped_for_joint;
  // Signed: a node that stopped before the failure (a bus it cannot keep up with) gives a negative
  // count, not an unsigned wrap-around to 1.8e19; null: it never stopped.
  summary["detection_cycles"] =
      node.stopped ? nlohmann::json(static_cast<std::int64_t>(node.stop_cycle) - static_cast<std::int64_t>(failed_cycle))
                   : nlohmann::json();
  summary["max_tip_displacement_m"] = failure.max_displacement_m;
  summary["time_to_rest_s"] = failure.rest_after_s;
  summary["boards_at_end"] = boards_json(loop, robot.model.n);
  summary["options"] = options_json(options);
}

ScenarioResult node_silent(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext&) {
  ScenarioResult r(robot);
  node_silent_run(robot, r.start_run("", given), r.summary);
  return r;
}

ScenarioResult joint_silent(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext&) {
  ScenarioResult r(robot);
  joint_silent_run(robot, r.start_run("", given), r.summary);
  return r;
}

}  // namespace flex::scenarios
