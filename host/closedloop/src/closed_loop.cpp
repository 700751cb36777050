#include "flex/closedloop/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "flex/boards/param_text.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/model/equilibrium.hpp"
#include "flex/robot/controller_setup.hpp"

namespace flex::closedloop {


ClosedLoop::ClosedLoop(const robot::Robot& robot, control::ImpedanceParams params, ClosedLoopOptions options)
    : robot_(robot),
      params_(std::move(params)),
      options_(options),
      plant_side_(robot, options_),
      boards_(robot, options_),
      controller_(robot.model),
      builtin_law_(robot.model, params_, controller_) {
  const int n = robot.model.n;
  const double ratio = robot.config.joint_rate_hz / robot.config.node_rate_hz;
  ticks_per_cycle_ = static_cast<int>(std::lround(ratio));
  if (ticks_per_cycle_ < 1 || std::abs(ratio - ticks_per_cycle_) > 1e-9) {
    throw std::invalid_argument("closed loop: joint_rate_hz must be a whole multiple of node_rate_hz");
  }
  if (options_.transport_delay_cycles < 0) throw std::invalid_argument("closed loop: transport_delay_cycles >= 0");
  tick_s_ = 1.0 / robot.config.joint_rate_hz;
  for (int i = 0; i < n; ++i) {
    const auto& joint = robot.config.joints[static_cast<std::size_t>(i)];
    TorqueLoopParams tl = joint.torque_loop;
    if (!options_.torque_feedback) tl.desired_motor_inertia_kgm2 = tl.motor_inertia_kgm2;
    fw::TorqueLoopCoefficients c;  // checked here for a message naming the field; the boards design their own
    const ParamCheck check = fw::design_torque_loop(tl, c);
    if (!check.ok()) {
      throw std::invalid_argument("closed loop: joint " + joint.name + ": " + key_name(check.field) + ": " +
                                  describe(check.status));
    }
  }
  params_.loop_correction = robot::loop_correction_for(robot, params_, {options_.transport_delay_cycles, options_.velocity_cutoff_hz});
  robot::check_condition18(robot, params_);  // with the applied damping (D_x with its loop correction)
  desired_inertia_ = robot::desired_motor_inertia(robot.config);
  if (!options_.torque_feedback) {
    for (int i = 0; i < n; ++i) desired_inertia_[i] = robot.config.joints[static_cast<std::size_t>(i)].torque_loop.motor_inertia_kgm2;
  }
  for (const auto* windows : {&options_.faults.joint_silent, &options_.faults.bus_off}) {
    for (const JointWindow& w : *windows) {
      if (w.joint < 1 || w.joint > n) {
        throw std::invalid_argument("closed loop: the fault plan names joint " + std::to_string(w.joint) + "; the robot has " +
                                    std::to_string(n));
      }
    }
  }
  reset_at_rest(robot::equilibrium(robot.config));
}

void ClosedLoop::reset_at_rest(const model::VectorJ& theta) {
  plant_side_.reset_at_rest(theta, params_.spring_stiffness_Nm_per_rad);
  controller_ = control::ControllerData(robot_.model);
  faulted_ = false;
  start_boards();
}

namespace {

// Half a joint tick: a window's edge against the cycles' start times, which sum ticks in floating
// point (a cycle meant to start at a window's edge may start a rounding error before it).
bool covers(const TimeWindow& w, double t_s, double tick_s) { return t_s >= w.from_s - 0.5 * tick_s && t_s < w.until_s - 0.5 * tick_s; }

}  // namespace

void ClosedLoop::apply_fault_plan(double t0_s) {
  const FaultPlan& plan = options_.faults;
  bool node_silent = false;
  for (const TimeWindow& w : plan.node_silent) node_silent = node_silent || covers(w, t0_s, tick_s_);
  node_->set_silent(node_silent);
  boards_.clear_silences();
  for (const JointWindow& w : plan.joint_silent) {
    if (covers(w.window, t0_s, tick_s_)) boards_.set_silent(w.joint - 1, true);
  }
  if (!bus_ || plan.bus_bursts.empty()) return;
  double loss = options_.bus.loss_probability, corruption = options_.bus.corruption_probability;
  for (const BusBurst& b : plan.bus_bursts) {
    if (covers(b.window, t0_s, tick_s_)) {
      loss = b.loss_probability;
      corruption = b.corruption_probability;
    }
  }
  bus_->set_fault_probabilities(loss, corruption);
}

void ClosedLoop::send_control(protocol::ControlCommand command, int target) {
  if (!node_ || !node_->send_control(command, target)) {
    throw std::logic_error("closed loop: no simulated node, or its control queue is full");
  }
}

void ClosedLoop::reset_board(int joint) { boards_.power_up(joint, params_); }

void ClosedLoop::start_boards() {
  const int n = robot_.model.n;
  if (n > protocol::kMaxJoints) {
    throw std::invalid_argument("closed loop: the protocol carries at most " + std::to_string(protocol::kMaxJoints) + " joints");
  }
  if (options_.can_bus) bus_ = std::make_unique<hal::sim::SimBus>(options_.bus, n + 1);
  boards_.power_up_all(params_);
  node::NodeCoreOptions node_options{n, options_.bus.fd};
  node_options.configure_boards = !options_.external_node;
  node_options.board_params.joints = n;
  for (int j = 0; j < n; ++j) node_options.board_params.params[j] = board_config(robot_, j, params_, options_).params;
  node_ = std::make_unique<node::NodeCore>(node_options);
  node_->set_period(1.0 / robot_.config.node_rate_hz);  // the law's RobotState::time_s
  finishing_ = false;
  // The node's frames in flight (see delivery_tick): over CAN the bus carries them (the
  // start-up's reach the boards at once); on the ideal bus they take transport_delay_cycles, the
  // start-up's too.
  const int delay = options_.can_bus ? 0 : options_.transport_delay_cycles;
  in_flight_.assign(static_cast<std::size_t>(std::max(delay, 1)), node::NodeCore::Output{});
  to_node_.clear();
  to_node_.reserve(hal::sim::SimBus::kQueueDepth);
  ideal_bus_dropped_ = 0;
  external_ticks_ = 0;
  if (options_.external_node) {
    plant_side_.engage_brakes(time_s());  // the boards wait in boot for the real node; their brakes hold from power-on
    return;
  }
  if (options_.bus_power_up) options_.bus_power_up();
  if (options_.node_boards_monitor) options_.node_boards_monitor(node_options.board_params);
  if (bus_) bus_->set_monitor(options_.bus_monitor);
  start_up(delay);
}

void ClosedLoop::start_up(int delay) {
  // Start-up, outside the clock, as on a real bus (the node's configuring and starting phases):
  // the node writes every board's set and reads its CRC back, one request per joint and cycle;
  // then its heartbeat and an idle command take the boards from boot to ready; in three ticks
  // their first states fall due; the node computes u = gbar(theta) from them and sends it with
  // enable; the boards enable on it (bumpless: the springs carry gravity) when it reaches them.
  // The plant does not move meanwhile. Each node cycle is followed by one node cycle's ticks of
  // the boards; the start-up ends with the tick that takes the enable (delivery_tick: over CAN
  // and without delay the cycle's first, else its last).
  const auto log = [&](const protocol::CanFrame* frames, int count) {
    if (options_.can_bus && options_.bus_monitor) {
      for (int i = 0; i < count; ++i) options_.bus_monitor(frames[i], 0.0);
    }
  };
  plant_side_.begin_tick();  // the springs' torque at rest, for every tick of the start-up
  const auto tick_boards = [&](const protocol::CanFrame* frames, int count, std::vector<protocol::CanFrame>* sent) {
    boards_.tick_at_rest(plant_side_, frames, count, [&](const protocol::CanFrame& f) {
      log(&f, 1);
      if (sent != nullptr) sent->push_back(f);
    });
  };
  controller_ = control::ControllerData(robot_.model);
  node_cycles_ = 0;
  // Ample for the configuration's requests (one per joint and answer, node_core.hpp) and the two
  // starting cycles: a board answers within a tick, its answer reaches the node the next cycle
  // (and the request takes the delay to reach it).
  const std::uint64_t max_start_cycles = 4 * (kTorqueLoopFieldCount + 8) * static_cast<std::uint64_t>(delay + 1);
  std::vector<protocol::CanFrame> states;
  std::uint64_t enabled_at = 0;  // the cycle whose frames carry the enable, + 1 (0: not yet)
  started_ = false;
  const auto not_started = [&](const std::string& why) {
    if (options_.law == nullptr) throw std::runtime_error("closed loop: the node did not start" + why);
    // The given law's failure, reported by started() and the node's stats: the node ends there
    // (it never enables later), the boards stay disabled, their brakes on.
    node::NodeCore::Output ignored;
    if (node_->phase() != node::NodePhase::kStopped) node_->finish(ignored);
    plant_side_.engage_brakes(time_s());
  };
  while (true) {
    const std::uint64_t cycle = node_cycles_;
    node::NodeCore::Output& sent = outbox(cycle);
    sent.count = 0;
    node_cycle(states.data(), static_cast<int>(states.size()), sent);
    log(sent.frames, sent.count);
    const bool running = node_->phase() == node::NodePhase::kRunning;
    if (!running && node_->phase() != node::NodePhase::kConfiguring && node_->phase() != node::NodePhase::kStarting) {
      const node::NodeStats& s = node_->stats();
      return not_started(std::string(": ") + (s.stop_reason == node::StopReason::kConfiguration ? boards::configuration_text(s.config)
                                                                                             : node::describe(s.stop_reason)));
    }
    if (node_cycles_ >= max_start_cycles) return not_started(" (its start-up did not end)");
    if (running && enabled_at == 0) enabled_at = cycle + 1;
    // The start-up ends with the tick that takes the enable (the cycle it is due in).
    const bool enable_due = running && cycle + 1 == enabled_at + (delay > 0 ? delay - 1 : 0);
    states.clear();
    const node::NodeCore::Output& due = outbox(cycle + 1);
    const int ticks = enable_due ? delivery_tick() + 1 : ticks_per_cycle_;
    for (int k = 0; k < ticks; ++k) {
      const bool delivers = k == delivery_tick();
      tick_boards(delivers ? due.frames : nullptr, delivers ? due.count : 0, &states);
    }
    if (enable_due) break;
  }
  for (const auto& f : states) {  // what the boards sent in the start-up's last cycle: on its way to the node
    if (bus_) {
      bus_->send(1, f, 0.0);
    } else {
      deliver_to_node(f);
    }
  }
  if (!boards_.all_enabled()) throw std::runtime_error("closed loop: a board did not enable at start-up");
  boards_.command() = node_->u();  // in flight: what every board applies from its first tick
  plant_side_.release_brakes();
  started_ = true;
}

hal::sim::SimBus& ClosedLoop::sim_bus() const {
  if (!bus_) throw std::logic_error("closed loop: the ideal bus has no simulated CAN bus (can_bus)");
  return *bus_;
}

node::NodeCore::Output& ClosedLoop::outbox(std::uint64_t cycle) { return in_flight_[cycle % in_flight_.size()]; }

int ClosedLoop::delivery_tick() const {
  // From the theta a state carries (sampled one tick before the node's cycle) to the boards'
  // first tick on the u computed from it: transport_delay_cycles node cycles, the design's loop
  // delay (loop_correction_for). So a frame of cycle c reaches the boards at the last tick of
  // cycle c + delay - 1: outbox(c + 1) in a ring of delay slots. Without delay, at the first tick
  // of its own cycle (one tick: the state's age).
  const int delay = options_.can_bus ? 0 : options_.transport_delay_cycles;
  return delay > 0 ? ticks_per_cycle_ - 1 : 0;
}

void ClosedLoop::deliver_to_node(const protocol::CanFrame& f) {
  if (to_node_.size() < to_node_.capacity()) {
    to_node_.push_back(f);
  } else {
    ++ideal_bus_dropped_;  // the node's receive queue is full (as on the simulated bus: counted)
  }
}

void ClosedLoop::node_cycle(const protocol::CanFrame* rx, int count, node::NodeCore::Output& out) {
  if (options_.node_params_monitor) options_.node_params_monitor(node_cycles_, params_);
  ++node_cycles_;
  if (finishing_) {
    finishing_ = false;
    node_->finish(out);
    return;
  }
  node_->cycle(options_.law != nullptr ? *options_.law : builtin_law_, rx, count, out);
}

void ClosedLoop::bus_cycle() {
  const double t0 = time_s();
  apply_fault_plan(t0);
  // The node: the states that reached it by its cycle start.
  bus_->run_until(t0);
  protocol::CanFrame rx[hal::sim::SimBus::kQueueDepth];  // the station's whole receive queue
  const int count = bus_->receive(0, t0, rx, hal::sim::SimBus::kQueueDepth);
  node::NodeCore::Output out;
  node_cycle(rx, count, out);
  for (int i = 0; i < out.count; ++i) bus_->send(0, out.frames[i], t0);
  faulted_ = node_->stats().stopped;
  for (int k = 0; k < ticks_per_cycle_; ++k) {
    const double t_s = t0 + k * tick_s_;
    bus_->run_until(t_s);
    protocol::CanFrame board_rx[hal::sim::SimBus::kQueueDepth];
    boards_.tick(
        plant_side_, t_s,
        [&](int j, const protocol::CanFrame*& frames) {
          frames = board_rx;
          return bus_->receive(j + 1, t_s, board_rx, hal::sim::SimBus::kQueueDepth);
        },
        [&](int j, const protocol::CanFrame& f) { bus_->send(j + 1, f, t_s); });
  }
}

int ClosedLoop::external_tick(const protocol::CanFrame* rx, int count, protocol::CanFrame* tx, int max) {
  if (!options_.can_bus || !options_.external_node) throw std::logic_error("closed loop: external_tick needs external_node");
  int sent = 0;
  const double t_s = time_s();
  apply_fault_plan(t_s);  // per tick: the real node's cycles are outside
  boards_.tick(
      plant_side_, t_s,
      [&](int, const protocol::CanFrame*& frames) {
        frames = rx;
        return count;
      },
      [&](int, const protocol::CanFrame& f) {
        if (sent < max) tx[sent++] = f;
      });
  ++external_ticks_;
  return sent;
}

void ClosedLoop::cycle() {
  if (options_.external_node) throw std::logic_error("closed loop: the node is outside (external_tick)");
  if (options_.can_bus) {
    bus_cycle();
  } else {
    ideal_cycle();
  }
}

void ClosedLoop::ideal_cycle() {
  const double t0 = time_s();
  apply_fault_plan(t0);
  const std::uint64_t cycle = node_cycles_;
  node::NodeCore::Output& sent = outbox(cycle);
  sent.count = 0;
  node_cycle(to_node_.data(), static_cast<int>(to_node_.size()), sent);
  to_node_.clear();
  faulted_ = node_->stats().stopped;
  const node::NodeCore::Output& due = outbox(cycle + 1);  // delivery_tick
  for (int k = 0; k < ticks_per_cycle_; ++k) {
    boards_.tick(
        plant_side_, t0 + k * tick_s_,
        [&](int, const protocol::CanFrame*& frames) {
          frames = due.frames;
          return k == delivery_tick() ? due.count : 0;
        },
        [&](int, const protocol::CanFrame& f) { deliver_to_node(f); });
  }
}

Energy ClosedLoop::energy() {
  const auto& s = plant_side_.plant().state();
  const sim::PlantEnergy pe = plant_side_.plant().energy();
  Energy e;
  e.link_kinetic = pe.link_kinetic_J;
  e.motor_kinetic = 0.5 * (desired_inertia_.array() * s.theta_d.array().square()).sum();
  e.spring = pe.spring_J;
  e.gravity = pe.gravity_J;
  // The controller's potential at the current theta (a fresh evaluation on the true theta).
  control::ControllerData probe = controller_;
  control::compute(robot_.model, params_, probe, s.theta, s.theta_d);
  e.controller = probe.potential_J;
  return e;
}

}  // namespace flex::closedloop
