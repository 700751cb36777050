// The robot as a library: a control law of one's own, run by the library. The library owns the
// loop at the robot's node rate, the start-up (every board configured from the robot file and
// confirmed by CRC, then enabled bumplessly), the supervision (node/node_core.hpp), the joint
// torque and rate limits and the stop; the law only returns u. A law that throws, returns a u
// that is not finite, or overruns its time budget stops the arm safely, with the reason; the
// boards' own clamps and checks stay in force whatever it returns.
//
//   auto arm = api::RobotSession::simulated(robot::load_robot());
//   api::ControlOptions o;
//   o.duration_s = 2.0;
//   const api::ControlResult r = arm->control([&](const node::RobotState& s) {
//     api::Torques t;
//     t.u_Nm = gravity_at(s.theta) - 200.0 * (s.theta - theta0) - 20.0 * s.theta_dot;
//     return t;
//   }, o);
//
// Backends: the simulated robot (its boards are the joint-board application behind the
// simulated CAN bus, the flexible-joint plant behind them), as fast as the CPU allows or paced to
// real time. One run's state is a ControlSession: step() is one node cycle and allocates nothing.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/node/control_law.hpp"
#include "flex/node/node_core.hpp"
#include "flex/robot/robot.hpp"

namespace flex::api {

struct ControlOptions {
  double duration_s = 1.0;   // robot time from the enable; then every joint disabled, brakes on
  double budget_s = 0.5e-3;  // a callback that takes longer stops the arm (half a 1 kHz cycle)
  bool real_time = false;    // each cycle paced to the wall clock; else as fast as the CPU allows
};

// A callback's answer: the joint torques u (one per joint, Nm), held to the library's limits
// (the joint's rated torque, the controller's torque rate limit); finished ends the run there.
struct Torques {
  model::VectorJ u_Nm;
  bool finished = false;
};
using Callback = std::function<Torques(const node::RobotState&)>;

struct ControlResult {
  bool started = false;     // every board configured and enabled
  bool completed = false;   // ran its duration, or the callback finished it
  node::StopReason stop_reason = node::StopReason::kNone;
  std::string reason;       // why it stopped, for people ("" if it did not)
  int stopped_for_joint = 0;
  std::uint64_t cycles = 0;  // running cycles
  double robot_time_s = 0.0;
  double callback_worst_s = 0.0;  // the callback's longest call (wall clock)
  std::uint64_t limited_cycles = 0;  // cycles whose u the library's limits changed
};

class ControlSession;

class RobotSession {
 public:
  // The simulated robot: fd false runs classic CAN.
  static std::unique_ptr<RobotSession> simulated(const robot::Robot& description, bool fd = true);

  ControlResult control(const Callback& callback, const ControlOptions& options);
  ControlResult control(node::ControlLaw& law, const ControlOptions& options);
  // A run cycle by cycle (the caller steps it); control() is start() and step() to the end.
  std::unique_ptr<ControlSession> start(node::ControlLaw& law, const ControlOptions& options);

  const robot::Robot& description() const { return robot_; }
  const model::Model& model() const { return robot_.model; }
  const control::ImpedanceParams& impedance_params() const { return params_; }  // the robot file's law
  const closedloop::ClosedLoop& simulation() const { return *loop_; }  // the simulated robot's plant and boards

 private:
  RobotSession(const robot::Robot& description, bool fd);
  robot::Robot robot_;
  bool fd_;
  control::ImpedanceParams params_;
  std::unique_ptr<closedloop::ClosedLoop> loop_;  // the simulated robot at rest, until a run starts
  int runs_ = 0;
};

class ControlSession {
 public:
  ControlSession(const robot::Robot& robot, closedloop::ClosedLoop& loop, node::ControlLaw& law, const ControlOptions& options, bool fd);
  static constexpr std::uint64_t kStartCycles = 2000;  // configuring and starting: 2 s at 1 kHz (12 cycles on the simulated bus)
  bool step();    // one node cycle; false once the run has ended (then every joint is disabled or stopped)
  void finish();  // ends a run early: every joint disabled (motor off, brake on)
  bool done() const { return done_; }
  ControlResult result() const;
  const node::NodeCore& node() const { return core_; }

 private:
  void exchange(const node::NodeCore::Output& out);  // the node's frames to the boards, one cycle of ticks
  closedloop::ClosedLoop& loop_;
  node::ControlLaw& law_;
  ControlOptions options_;
  node::NodeCore core_;
  std::vector<protocol::CanFrame> back_;  // the boards' frames for the next node cycle (capacity fixed at construction)
  std::uint64_t cycles_limit_ = 0;
  double period_s_;
  bool done_ = false, started_ = false, completed_ = false, start_timed_out_ = false;
  std::chrono::steady_clock::time_point next_;
};

// A user's callback as a control law: timed against the budget, u held to the limits.
class CallbackLaw final : public node::ControlLaw {
 public:
  CallbackLaw(const Callback& callback, const robot::Robot& robot, const control::ImpedanceParams& params, double budget_s);
  node::LawStatus compute(const node::RobotState& state, model::VectorJ& u) override;
  bool finished() const { return finished_; }
  double worst_s() const { return worst_s_; }
  std::uint64_t limited_cycles() const { return limited_; }

 private:
  const Callback& callback_;
  model::VectorJ limit_Nm_, previous_;
  double step_Nm_, budget_s_;
  bool have_previous_ = false, finished_ = false;
  double worst_s_ = 0.0;
  std::uint64_t limited_ = 0;
};

}  // namespace flex::api
