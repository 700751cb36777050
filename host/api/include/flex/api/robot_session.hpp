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
// Backends: the simulated robot (closedloop::ClosedLoop: the session's node on the simulated CAN
// bus, or the ideal one, its boards the joint-board application, the flexible-joint plant behind
// them; `flexctl sim` runs its scenarios on it), as fast as the CPU allows or paced to real time; a
// robot on a SocketCAN interface; a recorded trace (the law against the recording). One run's
// state is a ControlSession: step() is one node cycle (the step that ends a run also delivers the
// disable, ClosedLoop::cycles_to_deliver() cycles more, not paced) and allocates nothing. The
// RobotSession must outlive its runs: the simulated robot refers to the session's robot.
#pragma once

#include <chrono>
#include <csignal>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flex/api/impedance_laws.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/hal/socketcan/socketcan_port.hpp"
#include "flex/node/node_runner.hpp"
#include "flex/node/control_law.hpp"
#include "flex/node/node_core.hpp"
#include "flex/robot/robot.hpp"
#include "flex/trace/node_replay.hpp"

namespace flex::api {

struct ControlOptions {
  double duration_s = 1.0;   // robot time from the enable; then every joint disabled, brakes on (infinity: until finish())
  double budget_s = 0.5e-3;  // a callback that takes longer stops the arm (half a 1 kHz cycle)
  bool real_time = false;    // simulated: each cycle paced to the wall clock; else as fast as the CPU allows
  // A real interface: the run also ends after this much wall time, start-up included (0: the
  // duration plus the start timeout).
  double wall_limit_s = 0.0;
};

// A robot on a real CAN interface (SocketCAN): the node's loop at the robot file's rate on
// absolute deadlines (node/node_runner.hpp).
struct SocketCanOptions {
  node::RealtimeRequest realtime{};  // SCHED_FIFO and mlockall when permitted (a notice if not)
  bool lockstep = false;             // against `flexctl virtual-robot --lockstep`: each cycle waits for every state
  double start_timeout_s = 5.0;      // no state from every joint within this: nothing is enabled
  const volatile std::sig_atomic_t* stop = nullptr;  // set by a signal handler: end early (boards disabled)
};

// What a callback sees: the boards' latest reports (node::RobotState: theta, theta', tau, cycle,
// time), the link positions they imply, and the model's quantities at theta on request (each
// computed when asked, into the session's buffers: no allocation).
struct State : node::RobotState {
  State(const node::RobotState& reported, const model::VectorJ& q, const model::Model& model, model::Data& data)
      : node::RobotState(reported), q_rad(q), model_(model), data_(data) {}
  const model::VectorJ& q_rad;  // link positions, estimated from the joint torque sensors: theta - K^-1 tau
  const model::VectorJ& gravity() const;   // g(theta), Nm
  const model::MatrixJ& mass() const;      // M(theta), kg m^2
  const model::Jacobian& jacobian() const; // J(theta), 6 x n, rows [linear; angular], base frame
  const Eigen::Isometry3d& tip() const;    // f(theta), the tip's pose in the base frame
  const model::Model& model() const { return model_; }

 private:
  const model::Model& model_;
  model::Data& data_;
};

// A callback's answer: the joint torques u (one per joint, Nm), or a Cartesian set point for the
// built-in impedance law (the robot file's, CartesianImpedance) which then computes u. Either
// way u is held to the library's limits (the joint's rated torque, the controller's torque rate
// limit); finished ends the run there.
struct Command {
  model::VectorJ u_Nm;
  bool cartesian = false;  // true: u from the built-in law towards `target`; u_Nm is not used
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  bool finished = false;
  static Command torques(const model::VectorJ& u_Nm) {
    Command c;
    c.u_Nm = u_Nm;
    return c;
  }
  static Command cartesian_target(const Eigen::Isometry3d& pose) {
    Command c;
    c.cartesian = true;
    c.target = pose;
    return c;
  }
};
using Torques = Command;  // the name of the torque answer
using Callback = std::function<Command(const State&)>;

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
  // A real interface only: the bus side of the run (frames, deadlines, lateness) and the port's counts.
  node::NodeRunSummary bus{};
  hal::socketcan::PortStatus port{};
  // A trace replay only: the law's torques against the recorded node's (trace/node_replay.hpp).
  trace::LawReplayResult replay{};
};

// The simulated robot: the closed loop's options (transport, sensors, seed, the fault plan, the
// bus's monitors ...; its law is each run's, its node never external) and the impedance law's
// parameters (empty: the robot file's, robot::node_params; the loop adds its delay correction).
struct SimulationOptions {
  closedloop::ClosedLoopOptions loop;
  std::optional<control::ImpedanceParams> params;
  std::optional<model::VectorJ> rest_theta_rad;  // each run starts at rest at these motor positions (empty: the equilibrium)
};
// The default simulated robot: its node and boards on the simulated CAN bus, FD or classic.
SimulationOptions simulated_can_bus(bool fd = true);

class ControlSession;

// A run's duration in node cycles (infinity: no limit).
std::uint64_t running_cycles(double duration_s, double period_s);

// Why a run stopped, for people: the reason and the joint it names ("... (joint 3)"), or "".
std::string stop_text(node::StopReason reason, int joint);

class RobotSession {
 public:
  // The simulated robot: fd false runs classic CAN.
  static std::unique_ptr<RobotSession> simulated(const robot::Robot& description, bool fd = true);
  // The simulated robot as the options set it up (flexctl sim's scenarios; options.loop.law is
  // each run's, the given one is not used). Throws std::invalid_argument for options the closed
  // loop refuses, design::DesignError for a design that breaks condition (18),
  // std::runtime_error if the built-in law cannot start the robot up.
  static std::unique_ptr<RobotSession> simulated(const robot::Robot& description, const SimulationOptions& options);
  // The robot on a SocketCAN interface (vcan0, can0), in the robot file's bus format. Throws
  // std::runtime_error if the interface cannot be opened.
  static std::unique_ptr<RobotSession> socketcan(const robot::Robot& description, const std::string& iface,
                                                 const SocketCanOptions& options = {});
  // A recorded trace (a candump -L log of flexctl node, or one flexctl sim wrote): the law runs on
  // the recorded joints' frames, cycle by cycle as fast as the CPU allows, and its torques are
  // compared with those the recorded node sent (ControlResult::replay). Nothing moves: the
  // recording's states come whatever the law commands. Throws io::InputError for a bad log.
  static std::unique_ptr<RobotSession> replay(const robot::Robot& description, const std::string& trace_path);

  ControlResult control(const Callback& callback, const ControlOptions& options);
  ControlResult control(node::ControlLaw& law, const ControlOptions& options);
  // A run cycle by cycle (the caller steps it); control() is start() and step() to the end. Each
  // run starts from rest (SimulationOptions::rest_theta_rad, else the robot file's equilibrium),
  // its boards powered up anew; the start-up (every board configured, confirmed by CRC and enabled
  // bumplessly on the law's first u) is done when start returns, outside the robot's clock. The
  // simulated robot only (on a bus the library keeps the clock): std::logic_error otherwise.
  std::unique_ptr<ControlSession> start(node::ControlLaw& law, const ControlOptions& options);
  // The same under the simulation's own impedance law (node::ImpedanceLaw on simulation().params(),
  // which the caller may change between cycles; its data is simulation().controller()).
  std::unique_ptr<ControlSession> start(const ControlOptions& options);

  const robot::Robot& description() const { return robot_; }
  const model::Model& model() const { return robot_.model; }
  const control::ImpedanceParams& impedance_params() const { return params_; }  // the law's (SimulationOptions::params, else the robot file's)
  // The simulated robot: plant, boards, bus (std::logic_error on a bus or a replay).
  const closedloop::ClosedLoop& simulation() const;
  closedloop::ClosedLoop& simulation();              // the same, for a tip force between cycles
  bool on_bus() const { return port_ != nullptr; }
  bool replaying() const { return !trace_.empty(); }

 private:
  RobotSession(const robot::Robot& description, const SimulationOptions& options, bool simulated);
  ControlResult run_on_bus(node::ControlLaw& law, const ControlOptions& options);
  ControlResult run_replay(node::ControlLaw& law, const ControlOptions& options);
  std::unique_ptr<ControlSession> start_run(node::ControlLaw* law, const ControlOptions& options);
  // A fresh simulated robot under the built-in law (the session's parameters and options), at
  // rest at rest_theta_ if asked and set (else where the loop's construction puts it).
  void build_loop(bool at_rest_pose);
  robot::Robot robot_;
  bool fd_;
  control::ImpedanceParams params_;
  closedloop::ClosedLoopOptions simulation_;
  std::optional<model::VectorJ> rest_theta_;
  // The simulated robot of the last run started (before the first: at rest at the start pose, its
  // boards started under the built-in law, not stepped); a run's session shares its own.
  std::shared_ptr<closedloop::ClosedLoop> loop_;
  std::unique_ptr<hal::socketcan::SocketCanPort> port_;  // a real interface instead
  SocketCanOptions can_;
  std::vector<trace::TraceFrame> trace_;  // a replay's recording instead
  int runs_ = 0;
};

class ControlSession {
 public:
  ControlSession(std::shared_ptr<closedloop::ClosedLoop> loop, const ControlOptions& options);
  ~ControlSession();  // the loop forgets the run's law (which may end with the run)
  ControlSession(const ControlSession&) = delete;
  ControlSession& operator=(const ControlSession&) = delete;
  static constexpr std::uint64_t kStartCycles = 2000;  // a restart's start-up: 2 s at 1 kHz, then the run ends
  // One node cycle; false once the run has ended: its duration run (every joint disabled), the
  // law finished (the same), or the node stopped every joint (its stop on its way to the boards:
  // over CAN it reaches them in this cycle, on the ideal bus with its delay; control() waits
  // for it).
  bool step();
  void finish();  // ends a run early: every joint disabled (motor off, brake on)
  // After the run ended: one more node cycle of the simulated world, the node stopped or
  // finished (it sends nothing but what its phase sends; it never enables again); to watch the
  // safe reaction.
  void coast();
  // After a stop: the node's recovery (node::NodeCore::restart: every joint reset, started again
  // over the next cycles) and the run goes on; false (nothing done) if the node has not stopped.
  // If the boards are not all enabled again within kStartCycles, the run ends there (its
  // reason says so).
  bool restart();
  bool done() const { return done_; }
  ControlResult result() const;
  const node::NodeCore& node() const { return loop_->node(); }

 private:
  std::shared_ptr<closedloop::ClosedLoop> loop_;
  ControlOptions options_;
  std::uint64_t cycles_limit_ = 0;
  double period_s_;
  std::uint64_t starting_cycles_ = 0;  // since the last restart
  bool done_ = false, started_ = false, completed_ = false, start_timed_out_ = false;
  std::chrono::steady_clock::time_point next_;
};

// A user's callback as a control law: timed against the budget, u held to the limits.
class CallbackLaw final : public node::ControlLaw {
 public:
  CallbackLaw(const Callback& callback, const robot::Robot& robot, const control::ImpedanceParams& params, double budget_s);
  node::LawStatus compute(const node::RobotState& state, model::VectorJ& u) override;
  bool finished() const override { return finished_; }
  double worst_s() const { return worst_s_; }
  std::uint64_t limited_cycles() const { return limited_; }

 private:
  const Callback& callback_;
  const model::Model& model_;
  model::Data data_;
  model::VectorJ spring_Nm_per_rad_, limit_Nm_, previous_, q_;
  CartesianImpedance builtin_;  // for Cartesian answers
  double step_Nm_, budget_s_;
  bool have_previous_ = false, finished_ = false;
  double worst_s_ = 0.0;
  std::uint64_t limited_ = 0;
};

}  // namespace flex::api
