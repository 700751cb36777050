#include "flex/closedloop/joint_boards.hpp"

#include <stdexcept>
#include <string>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/robot/board_setup.hpp"

namespace flex::closedloop {

fw::JointAppConfig board_config(const robot::Robot& robot, int j, const control::ImpedanceParams& params,
                                const ClosedLoopOptions& options) {
  robot::BoardOptions b;
  b.classic = !options.bus.fd;
  b.torque_feedback = options.torque_feedback;
  b.brake_engage_s = options.brake_engage_s;
  // The tick of every node cycle the state goes out in: over CAN the second (its frames cross the
  // bus before the node's next cycle), on the ideal bus the last (the freshest theta the node's
  // next cycle can have). The start-up ends with the tick that takes the enable (delivery_tick):
  // over CAN and without delay one tick into a cycle, else at a cycle's end.
  const bool ends_on_cycle = !options.can_bus && options.transport_delay_cycles > 0;
  b.state_phase_ticks = options.can_bus ? 3 : ends_on_cycle ? 0 : 1;
  return robot::board_config(robot, j, params.torque_rate_limit_Nm_per_s, b);
}

JointBoards::JointBoards(const robot::Robot& robot, const ClosedLoopOptions& options) : robot_(robot), options_(options) {
  command_.setZero(robot.model.n);
}

void JointBoards::power_up_all(const control::ImpedanceParams& params) {
  const int n = robot_.model.n;
  apps_.assign(static_cast<std::size_t>(n), fw::JointApp{});
  for (int j = 1; j <= n; ++j) power_up(j, params);
  silent_.assign(static_cast<std::size_t>(n), false);
  held_.assign(static_cast<std::size_t>(n), false);
  command_.setZero(n);
}

void JointBoards::power_up(int joint, const control::ImpedanceParams& params) {
  fw::JointAppConfig c = board_config(robot_, joint - 1, params, options_);
  if (options_.board_storage) c.storage = options_.board_storage(joint, c.params);
  if (options_.board_identity) c.identity = options_.board_identity(joint);
  if (!fw::JointApp::create(c, apps_.at(static_cast<std::size_t>(joint - 1)))) {
    throw std::invalid_argument("closed loop: joint " + std::to_string(joint) + ": the board refuses the set its flash holds");
  }
}

bool JointBoards::all_enabled() const {
  for (const fw::JointApp& app : apps_) {
    if (app.state() != protocol::JointState::kEnabled) return false;
  }
  return true;
}

bool JointBoards::bus_off(int j, double t_s) const {
  for (const JointWindow& w : options_.faults.bus_off) {
    if (w.joint == j + 1 && t_s >= w.window.from_s && t_s < w.window.until_s) return true;
  }
  return false;
}

}  // namespace flex::closedloop
