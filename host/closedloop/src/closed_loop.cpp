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

namespace {

sim::PlantParams plant_params(const io::RobotConfig& config, bool friction) {
  sim::PlantParams p = robot::plant_params(config);
  if (!friction) {
    for (auto& j : p.joints) j.viscous_friction_Nms_per_rad = j.coulomb_friction_Nm = 0.0;
  }
  return p;
}

}  // namespace

ClosedLoop::ClosedLoop(const robot::Robot& robot, control::ImpedanceParams params, ClosedLoopOptions options)
    : robot_(robot),
      params_(std::move(params)),
      options_(options),
      plant_(robot.model, plant_params(robot.config, options.motor_friction)),
      controller_(robot.model) {
  const int n = robot.model.n;
  const double ratio = robot.config.joint_rate_hz / robot.config.node_rate_hz;
  ticks_per_cycle_ = static_cast<int>(std::lround(ratio));
  if (ticks_per_cycle_ < 1 || std::abs(ratio - ticks_per_cycle_) > 1e-9) {
    throw std::invalid_argument("closed loop: joint_rate_hz must be a whole multiple of node_rate_hz");
  }
  if (options_.plant_steps_per_tick < 1 || options_.transport_delay_cycles < 0) {
    throw std::invalid_argument("closed loop: plant_steps_per_tick >= 1 and transport_delay_cycles >= 0");
  }
  tick_s_ = 1.0 / robot.config.joint_rate_hz;
  if (!(options_.velocity_cutoff_hz > 0.0 && options_.velocity_cutoff_hz < 0.5 * robot.config.joint_rate_hz)) {
    throw std::invalid_argument("closed loop: velocity_cutoff_hz must be > 0 and below half the joint rate");
  }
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
    sensors_.emplace_back(robot::sensor_params(joint), options_.seed * 1000003ULL + static_cast<std::uint64_t>(i));
  }
  velocity_filter_ = fw::design_tau_dot(robot.config.joint_rate_hz, options_.velocity_cutoff_hz);
  params_.loop_correction = robot::loop_correction_for(robot, params_, {options_.transport_delay_cycles, options_.velocity_cutoff_hz});
  robot::check_condition18(robot, params_);  // with the applied damping (D_x with its loop correction)
  desired_inertia_ = robot::desired_motor_inertia(robot.config);
  if (!options_.torque_feedback) {
    for (int i = 0; i < n; ++i) desired_inertia_[i] = robot.config.joints[static_cast<std::size_t>(i)].torque_loop.motor_inertia_kgm2;
  }
  for (model::VectorJ* v : {&theta_measured_, &theta_dot_estimate_, &theta_previous_, &tau_m_, &u_applied_}) v->setZero(n);
  reset_at_rest(robot::equilibrium(robot.config));
}

void ClosedLoop::reset_at_rest(const model::VectorJ& theta) {
  const int n = robot_.model.n;
  model::Data data(robot_.model);
  model::VectorJ q = theta;
  const auto eq = model::link_equilibrium(robot_.model, data, params_.spring_stiffness_Nm_per_rad, theta, q);
  if (!eq.converged) throw std::runtime_error("closed loop: no static equilibrium for the initial motor position");
  sim::PlantState s;
  s.q = q;
  s.theta = theta;
  s.qd.setZero(n);
  s.theta_d.setZero(n);
  plant_.reset(s);
  controller_ = control::ControllerData(robot_.model);
  faulted_ = false;
  sample_boards();
  theta_previous_ = theta_measured_;
  theta_dot_estimate_.setZero(n);
  start_boards();
}

void ClosedLoop::set_bus_off(int joint, double from_s, double until_s) {
  const auto j = static_cast<std::size_t>(joint - 1);
  bus_off_from_s_.at(j) = from_s;
  bus_off_until_s_.at(j) = until_s;
}

void ClosedLoop::send_control(protocol::ControlCommand command, int target) {
  if (!node_ || !node_->send_control(command, target)) {
    throw std::logic_error("closed loop: no simulated node, or its control queue is full");
  }
}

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

void ClosedLoop::power_up_board(int joint) {
  fw::JointAppConfig c = board_config(robot_, joint - 1, params_, options_);
  if (options_.board_storage) c.storage = options_.board_storage(joint, c.params);
  if (options_.board_identity) c.identity = options_.board_identity(joint);
  if (!fw::JointApp::create(c, apps_.at(static_cast<std::size_t>(joint - 1)))) {
    throw std::invalid_argument("closed loop over CAN: joint " + std::to_string(joint) + ": the board refuses the set its flash holds");
  }
}

void ClosedLoop::reset_board(int joint) {
  power_up_board(joint);
}

void ClosedLoop::start_boards() {
  const int n = robot_.model.n;
  if (n > protocol::kMaxJoints) {
    throw std::invalid_argument("closed loop: the protocol carries at most " + std::to_string(protocol::kMaxJoints) + " joints");
  }
  if (options_.can_bus) bus_ = std::make_unique<hal::sim::SimBus>(options_.bus, n + 1);
  apps_.assign(static_cast<std::size_t>(n), fw::JointApp{});
  for (int j = 1; j <= n; ++j) power_up_board(j);
  node::NodeCoreOptions node_options{n, options_.bus.fd};
  node_options.configure_boards = !options_.external_node;
  node_options.board_params.joints = n;
  for (int j = 0; j < n; ++j) node_options.board_params.params[j] = board_config(robot_, j, params_, options_).params;
  node_ = std::make_unique<node::NodeCore>(node_options);
  joint_silent_.assign(static_cast<std::size_t>(n), false);
  bus_off_from_s_.assign(static_cast<std::size_t>(n), 0.0);
  bus_off_until_s_.assign(static_cast<std::size_t>(n), 0.0);
  brake_request_.assign(static_cast<std::size_t>(n), false);
  brake_since_s_.assign(static_cast<std::size_t>(n), 0.0);
  // The node's frames in flight (see delivery_tick): over CAN the bus carries them (the
  // start-up's reach the boards at once); on the ideal bus they take transport_delay_cycles, the
  // start-up's too.
  const int delay = options_.can_bus ? 0 : options_.transport_delay_cycles;
  in_flight_.assign(static_cast<std::size_t>(std::max(delay, 1)), node::NodeCore::Output{});
  to_node_.clear();
  to_node_.reserve(hal::sim::SimBus::kQueueDepth);
  external_ticks_ = 0;
  if (options_.external_node) {
    // The boards wait in boot for the real node; their spring-applied brakes hold from power-on.
    for (int j = 0; j < n; ++j) {
      brake_request_[static_cast<std::size_t>(j)] = true;
      brake_since_s_[static_cast<std::size_t>(j)] = time_s() - options_.brake_engage_s;
      plant_.set_brake(j, true);
    }
    return;
  }
  // Start-up, outside the clock, as on a real bus (the node's configuring and starting phases):
  // the node writes every board's set and reads its CRC back, one request per joint and cycle;
  // then its heartbeat and an idle command take the boards from boot to ready; in three ticks
  // their first states fall due; the node computes u = gbar(theta) from them and sends it with
  // enable; the boards enable on it (bumpless: the springs carry gravity) when it reaches them.
  // The plant does not move meanwhile. Each node cycle is followed by one node cycle's ticks of
  // the boards, the last by the one tick that takes the enable.
  if (options_.bus_power_up) options_.bus_power_up();
  if (options_.node_boards_monitor) options_.node_boards_monitor(node_options.board_params);
  if (bus_) bus_->set_monitor(options_.bus_monitor);
  const auto log = [&](const protocol::CanFrame* frames, int count) {
    if (options_.can_bus && options_.bus_monitor) {
      for (int i = 0; i < count; ++i) options_.bus_monitor(frames[i], 0.0);
    }
  };
  const model::VectorJ tau_rest = plant_.joint_torque();
  fw::JointOutputs out;
  const auto tick_boards = [&](const protocol::CanFrame* frames, int count, std::vector<protocol::CanFrame>* sent) {
    for (int j = 0; j < n; ++j) {
      fw::JointInputs in;
      in.theta = protocol::ThetaWire::from_double(theta_measured_[j]);
      in.tau_Nm = fw::TorqueQ::from_double(tau_rest[j]);
      if (board_tap_) board_tap_(j + 1, in, frames, count);
      apps_[static_cast<std::size_t>(j)].tick(frames, count, in, out);
      log(out.frames, out.frame_count);
      if (sent != nullptr) sent->insert(sent->end(), out.frames, out.frames + out.frame_count);
    }
  };
  controller_ = control::ControllerData(robot_.model);
  node_cycles_ = 0;
  // Ample for the configuration's requests (one per joint and answer, node_core.hpp) and the two
  // starting cycles: a board answers within a tick, its answer reaches the node the next cycle
  // (and the request takes the delay to reach it).
  const std::uint64_t max_start_cycles = 4 * (kTorqueLoopFieldCount + 8) * static_cast<std::uint64_t>(delay + 1);
  std::vector<protocol::CanFrame> states;
  std::uint64_t enabled_at = 0;  // the cycle whose frames carry the enable, + 1 (0: not yet)
  while (true) {
    const std::uint64_t cycle = node_cycles_;
    node::NodeCore::Output& sent = outbox(cycle);
    sent.count = 0;
    node_cycle(states.data(), static_cast<int>(states.size()), sent);
    log(sent.frames, sent.count);
    const bool running = node_->phase() == node::NodePhase::kRunning;
    if (!running && node_->phase() != node::NodePhase::kConfiguring && node_->phase() != node::NodePhase::kStarting) {
      const node::NodeStats& s = node_->stats();
      throw std::runtime_error(std::string("closed loop: the node did not start: ") +
                               (s.stop_reason == node::StopReason::kConfiguration ? boards::configuration_text(s.config)
                                                                                   : node::describe(s.stop_reason)));
    }
    if (node_cycles_ >= max_start_cycles) throw std::runtime_error("closed loop: the node did not start (its start-up did not end)");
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
  for (int j = 0; j < n; ++j) {
    if (apps_[static_cast<std::size_t>(j)].state() != protocol::JointState::kEnabled) {
      throw std::runtime_error("closed loop: a board did not enable at start-up");
    }
  }
  u_applied_ = controller_.u;
  for (int j = 0; j < n; ++j) plant_.set_brake(j, false);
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
  node_->cycle(robot_.model, params_, controller_, rx, count, out);
}

void ClosedLoop::bus_cycle() {
  const double t0 = time_s();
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
    board_tick(
        t_s,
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
  board_tick(
      t_s,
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

template <typename Source, typename Sink>
void ClosedLoop::board_tick(double t_s, Source&& source, Sink&& sink) {
  const int n = robot_.model.n;
  const model::VectorJ tau_true = plant_.joint_torque();
  for (int j = 0; j < n; ++j) {
    const auto js = static_cast<std::size_t>(j);
    const double tau = torque_reading(j, tau_true[j], t_s);
    const bool bus_off = t_s >= bus_off_from_s_[js] && t_s < bus_off_until_s_[js];
    fw::JointInputs in;
    in.theta = protocol::ThetaWire::from_double(theta_measured_[j]);
    in.theta_dot = protocol::ThetaDotWire::from_double(theta_dot_estimate_[j]);
    in.tau_Nm = fw::TorqueQ::from_double(tau);
    in.bus_off = bus_off;
    const protocol::CanFrame* frames = nullptr;
    int count = source(j, frames);
    if (bus_off) count = 0;  // what arrived is lost to a bus-off controller
    if (board_tap_) board_tap_(j + 1, in, frames, count);
    const fw::JointOutputs out = apps_[js].tick(frames, count, in);
    tau_m_[j] = out.motor_torque_Nm.to_double();
    u_applied_[j] = apps_[js].command_Nm().to_double();
    // The brake engages brake_engage_s after it was commanded (spring-applied: released by power).
    if (out.brake && !brake_request_[js]) brake_since_s_[js] = t_s;
    brake_request_[js] = out.brake;
    plant_.set_brake(j, out.brake && t_s - brake_since_s_[js] >= options_.brake_engage_s - 1e-12);
    if (joint_silent_[js] || bus_off) continue;
    for (int i = 0; i < out.frame_count; ++i) sink(j, out.frames[i]);
  }
  advance_plant();
}

void ClosedLoop::sample_boards() {
  const auto& s = plant_.state();
  for (int i = 0; i < robot_.model.n; ++i) {
    theta_measured_[i] = options_.ideal_sensors ? s.theta[i] : sensors_[static_cast<std::size_t>(i)].encoder_rad(s.theta[i]);
    if (encoder_fault_) theta_measured_[i] = encoder_fault_(i + 1, s.t_s, theta_measured_[i]);
  }
}

double ClosedLoop::torque_reading(int j, double true_torque_Nm, double t_s) {
  auto& sensor = sensors_[static_cast<std::size_t>(j)];
  if (options_.ideal_sensors) return torque_fault_ ? torque_fault_(j + 1, t_s, true_torque_Nm) : true_torque_Nm;
  const double analog = sensor.analog_Nm(true_torque_Nm);
  return sensor.adc_Nm(torque_fault_ ? torque_fault_(j + 1, t_s, analog) : analog);
}

void ClosedLoop::advance_plant() {
  const int n = robot_.model.n;
  plant_.set_motor_torque(tau_m_);
  const double h = tick_s_ / options_.plant_steps_per_tick;
  for (int k = 0; k < options_.plant_steps_per_tick; ++k) plant_.step(h);
  // The boards' velocity estimate from their encoders (difference and first-order low-pass).
  sample_boards();
  for (int i = 0; i < n; ++i) {
    theta_dot_estimate_[i] = velocity_filter_.pole * theta_dot_estimate_[i] +
                             velocity_filter_.gain_per_s * (theta_measured_[i] - theta_previous_[i]);
  }
  theta_previous_ = theta_measured_;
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
  const std::uint64_t cycle = node_cycles_;
  node::NodeCore::Output& sent = outbox(cycle);
  sent.count = 0;
  node_cycle(to_node_.data(), static_cast<int>(to_node_.size()), sent);
  to_node_.clear();
  faulted_ = node_->stats().stopped;
  const node::NodeCore::Output& due = outbox(cycle + 1);  // delivery_tick
  for (int k = 0; k < ticks_per_cycle_; ++k) {
    board_tick(
        t0 + k * tick_s_,
        [&](int, const protocol::CanFrame*& frames) {
          frames = due.frames;
          return k == delivery_tick() ? due.count : 0;
        },
        [&](int, const protocol::CanFrame& f) { deliver_to_node(f); });
  }
}

Energy ClosedLoop::energy() {
  const auto& s = plant_.state();
  const sim::PlantEnergy pe = plant_.energy();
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
