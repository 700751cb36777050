// RobotSession on a real CAN interface: the node's runner (node/node_runner.hpp) with the
// session's law, the boards configured from the robot file and confirmed by CRC first.
#include <cmath>

#include "flex/api/robot_session.hpp"

namespace flex::api {

ControlResult RobotSession::run_on_bus(node::ControlLaw& law, const ControlOptions& options) {
  if (!(options.duration_s >= 0.0) || !(options.budget_s > 0.0) || !(options.wall_limit_s >= 0.0)) {
    throw std::invalid_argument("robot session: duration_s and wall_limit_s must be >= 0 and budget_s > 0");
  }
  if (!std::isfinite(options.duration_s) && !(options.wall_limit_s > 0.0 && std::isfinite(options.wall_limit_s))) {
    throw std::invalid_argument("robot session: on a bus, a duration_s without end needs a finite wall_limit_s");
  }
  node::NodeCoreOptions core = robot::node_core_options(robot_, fd_, true);
  core.pace_when_stopped = true;  // a lockstep virtual robot keeps its time through the safe stop
  const double period_s = 1.0 / robot_.config.node_rate_hz;
  node::NodeRunOptions run;
  run.running_cycles = running_cycles(options.duration_s, period_s);
  run.duration_s = options.wall_limit_s > 0.0 ? options.wall_limit_s : options.duration_s + can_.start_timeout_s;
  run.start_timeout_s = can_.start_timeout_s;
  run.realtime = can_.realtime;
  run.lockstep = can_.lockstep;
  run.stop = can_.stop;
  run.cycles_after_stop = 200;  // 0.2 s at 1 kHz: the stop reaches every board, a lockstep robot runs its safe reaction
  ++runs_;
  ControlResult r;
  r.bus = node::run_node(law, period_s, *port_, core, run);
  r.port = port_->status();
  r.started = r.bus.started;
  r.stop_reason = r.bus.stop_reason;
  r.stopped_for_joint = r.bus.stopped_for_joint;
  r.cycles = r.bus.stopped ? r.bus.stop_cycle : r.bus.cycles;  // running cycles, as on the simulated robot
  r.robot_time_s = static_cast<double>(r.cycles) * period_s;
  r.completed = r.started && r.stop_reason == node::StopReason::kNone;
  if (r.stop_reason != node::StopReason::kNone) {
    r.reason = stop_text(r.stop_reason, r.stopped_for_joint);
  } else if (!r.started) {
    r.reason = "no state from every joint within the start timeout: nothing was enabled";
  }
  return r;
}

}  // namespace flex::api
