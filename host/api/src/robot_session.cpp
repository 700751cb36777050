#include "flex/api/robot_session.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "flex/io/input_error.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/trace/candump_log.hpp"

namespace flex::api {

SimulationOptions simulated_can_bus(bool fd) {
  SimulationOptions o;
  o.loop.can_bus = true;
  o.loop.bus.fd = fd;
  return o;
}

std::uint64_t running_cycles(double duration_s, double period_s) {
  const double cycles = duration_s / period_s;
  if (!(cycles < 1e18)) return std::numeric_limits<std::uint64_t>::max();  // infinity: until finish()
  return static_cast<std::uint64_t>(std::llround(cycles));
}

std::string stop_text(node::StopReason reason, int joint) {
  if (reason == node::StopReason::kNone) return "";
  return std::string(node::describe(reason)) + (joint > 0 ? " (joint " + std::to_string(joint) + ")" : "");
}

const model::VectorJ& State::gravity() const { return model::gravity(model_, data_, theta); }
const model::MatrixJ& State::mass() const { return model::crba(model_, data_, theta); }
const model::Jacobian& State::jacobian() const { return model::jacobian(model_, data_, theta); }
const Eigen::Isometry3d& State::tip() const { return model::forward_kinematics(model_, data_, theta); }

CallbackLaw::CallbackLaw(const Callback& callback, const robot::Robot& robot, const control::ImpedanceParams& params, double budget_s)
    : callback_(callback), model_(robot.model), data_(robot.model), spring_Nm_per_rad_(params.spring_stiffness_Nm_per_rad),
      builtin_(robot, params), step_Nm_(params.torque_rate_limit_Nm_per_s * params.period_s), budget_s_(budget_s) {
  const int n = robot.model.n;
  q_.setZero(n);
  limit_Nm_.resize(n);
  previous_.setZero(n);
  for (int j = 0; j < n; ++j) limit_Nm_[j] = robot.config.joints.at(static_cast<std::size_t>(j)).joint_torque_limit_Nm;
}

node::LawStatus CallbackLaw::compute(const node::RobotState& state, model::VectorJ& u) {
  const auto start = std::chrono::steady_clock::now();
  q_ = state.theta - state.tau.cwiseQuotient(spring_Nm_per_rad_);
  const Command t = callback_(State(state, q_, model_, data_));  // an exception goes to the node, which stops the arm
  if (t.cartesian) {
    builtin_.set_target(t.target);  // a target that is not finite throws: the node stops the arm
    const node::LawStatus s = builtin_.compute(state, u);
    if (s != node::LawStatus::kOk) return s;
  }
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  worst_s_ = std::max(worst_s_, took_s);
  if (took_s > budget_s_) return node::LawStatus::kOverran;
  if (t.finished) finished_ = true;
  if (!t.cartesian) {
    if (t.u_Nm.size() != u.size()) return node::LawStatus::kFailed;
    u = t.u_Nm;
  }
  if (!u.allFinite()) return node::LawStatus::kOk;  // the node stops on it, by name
  // The library's limits: the rated torque, and from the second cycle on the rate limit.
  model::VectorJ held = u.cwiseMax(-limit_Nm_).cwiseMin(limit_Nm_);
  if (have_previous_) held = held.array().max(previous_.array() - step_Nm_).min(previous_.array() + step_Nm_).matrix();
  if (held != u) ++limited_;
  u = held;
  previous_ = u;
  have_previous_ = true;
  return node::LawStatus::kOk;
}

RobotSession::RobotSession(const robot::Robot& description, const SimulationOptions& options, bool simulated)
    : robot_(description), fd_(options.loop.bus.fd), params_(options.params ? *options.params : robot::node_params(description)),
      simulation_(options.loop), rest_theta_(options.rest_theta_rad) {
  if (!simulated) return;
  if (simulation_.external_node) throw std::invalid_argument("robot session: the simulated robot's node is the session's (external_node)");
  simulation_.law = nullptr;
  build_loop(true);  // at rest, until a run starts
}

void RobotSession::build_loop(bool at_rest_pose) {
  loop_ = std::make_shared<closedloop::ClosedLoop>(robot_, params_, simulation_);
  if (rest_theta_ && at_rest_pose) loop_->reset_at_rest(*rest_theta_);
}

std::unique_ptr<RobotSession> RobotSession::simulated(const robot::Robot& description, bool fd) {
  return simulated(description, simulated_can_bus(fd));
}

std::unique_ptr<RobotSession> RobotSession::simulated(const robot::Robot& description, const SimulationOptions& options) {
  return std::unique_ptr<RobotSession>(new RobotSession(description, options, true));
}

std::unique_ptr<RobotSession> RobotSession::socketcan(const robot::Robot& description, const std::string& iface,
                                                      const SocketCanOptions& options) {
  const bool fd = description.config.bus.format == "fd";
  std::unique_ptr<RobotSession> s(new RobotSession(description, simulated_can_bus(fd), false));
  s->port_ = std::make_unique<hal::socketcan::SocketCanPort>(iface, hal::socketcan::PortOptions{fd, 0});
  s->can_ = options;
  return s;
}

std::unique_ptr<RobotSession> RobotSession::replay(const robot::Robot& description, const std::string& trace_path) {
  std::unique_ptr<RobotSession> s(new RobotSession(description, simulated_can_bus(description.config.bus.format == "fd"), false));
  s->trace_ = trace::read_log_file(trace_path).frames;
  if (s->trace_.empty()) throw io::InputError(trace_path, 0, "the trace holds no frame");
  return s;
}

ControlResult RobotSession::run_replay(node::ControlLaw& law, const ControlOptions& options) {
  if (!(options.budget_s > 0.0)) throw std::invalid_argument("robot session: budget_s must be > 0");
  ++runs_;
  ControlResult r;
  r.replay = trace::replay_law_into_node(robot_, trace_, fd_, law);
  if (!r.replay.problem.empty()) {
    r.reason = r.replay.problem;
    return r;
  }
  r.started = r.replay.commands_compared > 0;
  r.stop_reason = r.replay.stop_reason;
  r.cycles = r.replay.commands_compared;
  r.robot_time_s = static_cast<double>(r.cycles) / robot_.config.node_rate_hz;
  r.completed = r.started && !r.replay.stopped;
  if (r.replay.stopped) r.reason = stop_text(r.stop_reason, 0);
  return r;
}

const closedloop::ClosedLoop& RobotSession::simulation() const {
  if (!loop_) throw std::logic_error("robot session: a robot on a bus or a replay has no simulation");
  return *loop_;
}

closedloop::ClosedLoop& RobotSession::simulation() {
  return const_cast<closedloop::ClosedLoop&>(static_cast<const RobotSession&>(*this).simulation());
}

std::unique_ptr<ControlSession> RobotSession::start_run(node::ControlLaw* law, const ControlOptions& options) {
  if (!loop_) throw std::logic_error("robot session: a run cycle by cycle is for the simulated robot (on a bus or a replay the library keeps the clock)");
  if (!(options.duration_s >= 0.0) || !(options.budget_s > 0.0)) {
    throw std::invalid_argument("robot session: duration_s must be >= 0 and budget_s > 0");
  }
  // A fresh simulated robot (the session's parameters, the sensors' seed, no tip force, no tap)
  // at rest at the start pose; a given law starts it up again, simulation() being the new robot
  // meanwhile (a callback may read it).
  if (runs_++ > 0) build_loop(law == nullptr);  // a given law's start-up below puts it at rest
  if (law != nullptr) {
    loop_->set_law(law);
    try {
      loop_->reset_at_rest(rest_theta_ ? *rest_theta_ : robot::equilibrium(robot_.config));
    } catch (...) {
      loop_->set_law(nullptr);  // no run holds the law: the loop must not keep it past the caller's
      throw;
    }
  }
  return std::make_unique<ControlSession>(loop_, options);
}

std::unique_ptr<ControlSession> RobotSession::start(node::ControlLaw& law, const ControlOptions& options) { return start_run(&law, options); }

std::unique_ptr<ControlSession> RobotSession::start(const ControlOptions& options) { return start_run(nullptr, options); }

ControlResult RobotSession::control(node::ControlLaw& law, const ControlOptions& options) {
  if (port_) return run_on_bus(law, options);
  if (!trace_.empty()) return run_replay(law, options);
  const std::unique_ptr<ControlSession> s = start(law, options);
  while (s->step()) {
  }
  // A stop ends the run in the cycle it goes out; on the ideal bus with a delay it is still on its
  // way to the boards: let it arrive, as over CAN, before saying the run is over.
  if (s->node().phase() == node::NodePhase::kStopped) {
    for (int k = 1; k < simulation().cycles_to_deliver(); ++k) s->coast();
  }
  return s->result();
}

ControlResult RobotSession::control(const Callback& callback, const ControlOptions& options) {
  CallbackLaw law(callback, robot_, params_, options.budget_s);
  ControlResult r = control(static_cast<node::ControlLaw&>(law), options);
  r.callback_worst_s = law.worst_s();
  r.limited_cycles = law.limited_cycles();
  return r;
}

ControlSession::ControlSession(std::shared_ptr<closedloop::ClosedLoop> loop, const ControlOptions& options)
    : loop_(std::move(loop)), options_(options), period_s_(loop_->tick_s() * loop_->ticks_per_cycle()),
      next_(std::chrono::steady_clock::now()) {
  cycles_limit_ = running_cycles(options.duration_s, period_s_);
  started_ = loop_->started();
  done_ = !started_;  // the start-up failed: nothing was enabled (result() says why)
}

ControlSession::~ControlSession() { loop_->set_law(nullptr); }

bool ControlSession::step() {
  if (done_) return false;
  if (loop_->node().phase() == node::NodePhase::kRunning && loop_->node().stats().cycles >= cycles_limit_) {
    finish();  // a duration of 0: the law is never asked
    return false;
  }
  if (options_.real_time) {
    next_ += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_s_));
    std::this_thread::sleep_until(next_);
  }
  loop_->cycle();
  const node::NodePhase phase = loop_->node().phase();
  if (phase == node::NodePhase::kStopped || phase == node::NodePhase::kFinished) {  // the stop went out this cycle
    done_ = true;
    return false;
  }
  if (phase == node::NodePhase::kStarting && ++starting_cycles_ >= kStartCycles) {  // a restart that does not come back
    start_timed_out_ = true;
    finish();
    return false;
  }
  if (phase == node::NodePhase::kRunning && (loop_->node().stats().cycles >= cycles_limit_ || loop_->law().finished())) {
    finish();
    return false;
  }
  return true;
}

void ControlSession::finish() {
  if (done_) return;
  loop_->finish();  // disable: motors off, brakes on
  for (int k = 0; k < loop_->cycles_to_deliver(); ++k) loop_->cycle();
  completed_ = started_ && !start_timed_out_;
  done_ = true;
}

void ControlSession::coast() {
  if (!done_) throw std::logic_error("control session: coast() is for after the run (step() while it runs)");
  loop_->cycle();
}

bool ControlSession::restart() {
  if (!done_ || completed_ || !loop_->restart_node()) return false;
  done_ = false;
  starting_cycles_ = 0;
  return true;
}

ControlResult ControlSession::result() const {
  ControlResult r;
  const node::NodeStats& s = loop_->node().stats();
  r.started = started_;
  r.completed = completed_;
  r.stop_reason = s.stop_reason;
  r.stopped_for_joint = s.stopped_for_joint;
  if (!started_ && s.stop_reason == node::StopReason::kNone) {
    r.reason = "the start-up did not end: the law gave no u for the boards to enable on";
  }
  if (s.stop_reason != node::StopReason::kNone) {
    r.reason = stop_text(s.stop_reason, s.stopped_for_joint);
  }
  // Last: the node's stop that the restart was to recover from is still in its statistics.
  if (start_timed_out_) r.reason = "the boards were not all enabled again within " + std::to_string(kStartCycles) + " node cycles of the restart";
  r.cycles = s.cycles;
  r.robot_time_s = static_cast<double>(s.cycles) * period_s_;
  return r;
}

}  // namespace flex::api
