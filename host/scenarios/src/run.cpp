// A scenario's runs: each its own trace and, over CAN, its own log of the bus as a listener would
// write it (candump -L, interface sim0, the simulated time in whole microseconds, sim_log_time.hpp).
#include <cmath>

#include "flex/scenarios/scenario.hpp"
#include "flex/trace/candump_log.hpp"
#include "flex/trace/node_replay.hpp"
#include "flex/trace/sim_log_time.hpp"

namespace flex::scenarios {

ScenarioResult::ScenarioResult(const robot::Robot& robot)
    : n_joints_(robot.model.n), joint_rate_hz_(robot.config.joint_rate_hz), node_rate_hz_(robot.config.node_rate_hz) {}

Run& ScenarioResult::start_run(const std::string& name, const closedloop::ClosedLoopOptions& options) {
  for (const Run& r : runs) {
    if (r.name == name) throw std::logic_error("scenario: two runs named '" + name + "'");
  }
  Run& run = runs.emplace_back(name, n_joints_);
  run.options = options;
  std::string* log = &run.can_log;
  const double joint_rate_hz = joint_rate_hz_, node_rate_hz = node_rate_hz_;
  run.options.bus_monitor = [log, joint_rate_hz, node_rate_hz](const protocol::CanFrame& f, double t_s) {
    const std::int64_t t_ns = trace::sim_log_time_ns(std::llround(t_s * 1e9), joint_rate_hz, node_rate_hz);
    trace::append_line(*log, trace::from_frame(f, t_ns, trace::kSimInterface));
    *log += '\n';
  };
  trace::NodeInputs* inputs = &run.node_inputs;
  run.options.node_params_monitor = [inputs](std::uint64_t cycle, const control::ImpedanceParams& params) {
    inputs->record(cycle, params);
  };
  run.options.node_boards_monitor = [inputs](const node::BoardConfigOptions& boards) {
    inputs->boards.assign(boards.params, boards.params + boards.joints);
  };
  // The boards powered up again (a reset_at_rest): the log is theirs from here.
  run.options.bus_power_up = [log, inputs] {
    log->clear();
    inputs->changes.clear();
    inputs->boards.clear();
  };
  return run;
}

}  // namespace flex::scenarios
