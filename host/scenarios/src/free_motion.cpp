// free-motion: released at rest from off the set point, no external force; V of (15) must not
// increase (passivity) and the arm must come back.
#include "common.hpp"

namespace flex::scenarios {

ScenarioResult free_motion(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext&) {
  closedloop::ClosedLoopOptions options = given;
  options.ideal_sensors = true;  // the energy check is about the control law, not sensor noise
  ScenarioResult r(robot);
  Run& run = r.start_run("", options);
  model::VectorJ theta = robot::equilibrium(robot.config);
  theta[0] += 0.05;  // ~3 deg on three joints: a few cm and degrees at the tip
  theta[3] += 0.05;
  theta[5] -= 0.05;
  Arm arm(robot, robot::impedance_params(robot), run.options, theta);
  closedloop::ClosedLoop& loop = arm.loop();
  const double e0 = loop.energy().total();
  run.trace.record(loop, e0);
  run_for(arm, 10.0, run.trace, "free-motion", [](closedloop::ClosedLoop&) {});
  // The largest rise of V anywhere: V(t) minus the lowest V before t (0 if V never rises).
  double max_increase = 0.0;
  double max_step_increase = 0.0;
  double lowest = e0;
  double previous = e0;
  const std::size_t e = run.trace.column("energy_J");
  for (std::size_t k = 0; k < run.trace.rows(); ++k) {
    const double v = run.trace.at(k, e);
    lowest = std::min(lowest, v);
    max_increase = std::max(max_increase, v - lowest);
    max_step_increase = std::max(max_step_increase, v - previous);
    previous = v;
  }
  r.summary["initial_energy_J"] = e0;
  r.summary["max_energy_increase_J"] = max_increase;
  r.summary["max_energy_increase_definition"] = "max over t of V(t) - min over s <= t of V(s), every node cycle";
  r.summary["max_energy_increase_per_cycle_J"] = max_step_increase;
  r.summary["final_energy_J"] = previous;
  r.summary["final_error_m"] = loop.controller().pose_error.head<3>().norm();
  r.summary["final_error_note"] = "|f(theta) - x_s|: the controller regulates the motor-side tip; the link-side tip sags by K^-1 g";
  r.summary["duration_s"] = 10.0;
  r.summary["options"] = options_json(options);
  return r;
}

}  // namespace flex::scenarios
