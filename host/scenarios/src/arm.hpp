// A scenario's robot: the library's simulated robot (api::RobotSession, set up by the scenario's
// options) in one run under its own impedance law, which the scenario retunes between cycles
// (loop().params()), its ground truth read from loop(). The run has no time limit: the scenario
// ends it. After the node stopped every joint the simulated world runs on (the safe reaction).
#pragma once

#include <limits>
#include <memory>
#include <optional>

#include "flex/api/robot_session.hpp"

namespace flex::scenarios {

class Arm {
 public:
  // rest_theta: the motor positions the run starts at rest from (empty: the robot's equilibrium).
  Arm(const robot::Robot& robot, const control::ImpedanceParams& params, const closedloop::ClosedLoopOptions& options,
      std::optional<model::VectorJ> rest_theta = std::nullopt)
      : session_(api::RobotSession::simulated(robot, api::SimulationOptions{options, params, std::move(rest_theta)})),
        run_(session_->start(unlimited())) {}
  closedloop::ClosedLoop& loop() { return session_->simulation(); }
  // One node cycle of the world: the run's step, or after a stop the world's.
  void cycle() {
    if (run_->done()) {
      run_->coast();
    } else {
      run_->step();
    }
  }
  bool restart() { return run_->restart(); }  // the node's recovery after a stop

 private:
  static api::ControlOptions unlimited() {
    api::ControlOptions o;
    o.duration_s = std::numeric_limits<double>::infinity();
    return o;
  }
  std::unique_ptr<api::RobotSession> session_;
  std::unique_ptr<api::ControlSession> run_;
};

}  // namespace flex::scenarios
