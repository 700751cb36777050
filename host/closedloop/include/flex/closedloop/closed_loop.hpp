// The whole robot closed in simulation: the central node (node_core.hpp: the impedance law at its
// rate, 1 kHz, and its supervision), the 7 joint boards (the joint-board application of the
// firmware source, fixed point: state machine, watchdog, the torque loop (17) at 3 kHz, its
// clamps and rate limit) and the plant (12). The boards are always the application behind a bus;
// the transport is one of two:
//   direct (the default): an ideal in-process bus: no loss, no wire time, no arbitration. The
//     boards send their state in the last tick of every node cycle, and it reaches the node at its
//     next cycle (theta one tick old); the node's frames reach every board so that from a theta
//     sample to the u computed from it is `transport_delay_cycles` node cycles (without delay,
//     one tick: the state's age).
//   can_bus: the simulated CAN bus (below).
// Both carry the same frames, so both have the wire's quantization, the boards' checks and the
// node's supervision.
//
// One node cycle: the node reads the joint states the boards last reported (theta, theta'),
// computes u and sends it. Each joint tick: every board samples its encoder and torque sensor,
// runs eq. (17) with its latest u, and the plant advances with the motor torques for one tick
// (plant_steps_per_tick steps).
//
// Sensors: `modeled` uses the config's encoder and torque-sensor models (quantization, noise,
// offset; seeded); `ideal` passes the plant's theta and K (theta - q) unchanged. The boards
// report theta' from their encoder by a difference over one tick and a first-order low-pass
// (velocity_cutoff_hz), the estimator design of the torque loop.
//
// With can_bus, node and boards talk over the simulated CAN bus (hal/sim/sim_bus.hpp): every
// board sends its state as a frame in the second tick of every node cycle, and applies the
// command frame from its first tick after the frame's end;
// the node reads the states that arrived by its cycle start (theta, theta' in their wire formats),
// sends its command at once, and supervises: a joint whose state is missing twice in a row (within
// 3 cycles of its last state), or a
// failed gbar, makes it order every joint to a safe stop (control frame kStop) and go quiet.
// From theta sampled to u applied this is again ~1.5 node cycles on average (1 ms + hold).
// The node's side is flex/node/node_core.hpp, the same code `flexctl node` runs on SocketCAN; its
// law is the impedance law on params() or a given one (ClosedLoopOptions::law): api::RobotSession's
// simulated robot is this loop, and flexctl sim's scenarios run on it through the session.
//
// At its start-up (either transport) the simulated node configures its boards as flexctl node does (every board's
// parameter set written (board_params: the torque loop and the supervision limits), its
// configuration CRC confirmed, node_core.hpp's configuring phase),
// outside the clock: the boards power up with the robot's set as their flash would keep it, and
// the node's write leaves it as the wire carries it (binary32).
//
// With external_node (and can_bus), the node is outside: the boards start in boot and wait for a
// real node's heartbeat and enable, and frames come and go through external_tick() (one joint
// tick: the frames delivered to every board, the frames the boards send). `flexctl
// virtual-robot` puts this behind a SocketCAN interface.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "flex/control/impedance_controller.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/firmware/torque_loop.hpp"
#include "flex/hal/sim/sim_bus.hpp"
#include "flex/node/node_core.hpp"
#include "flex/robot/board_setup.hpp"
#include "flex/robot/robot.hpp"
#include "flex/closedloop/joint_boards.hpp"
#include "flex/closedloop/plant_side.hpp"
#include "flex/sim/plant.hpp"

namespace flex::closedloop {

// What goes wrong in a run, and when: fault injection, fixed before the run. Times are the loop's
// (time_s(), from 0 at its last reset_at_rest).
struct TimeWindow {
  double from_s = 0.0, until_s = std::numeric_limits<double>::infinity();
};
struct JointWindow {
  int joint = 1;  // 1-based
  TimeWindow window;
};
struct BusBurst {
  TimeWindow window;
  double loss_probability = 0.0, corruption_probability = 0.0;
};
// A sensor fault: called with every reading of a joint (1-based) at time t_s, the value the
// sensor model produced (the encoder's theta; the torque sensor's analog value, before its ADC: a
// saturated reading ends at the ADC's range), returns what the board reads.
using SensorFault = std::function<double(int joint, double t_s, double value)>;
struct FaultPlan {
  // Per node cycle: a window covers the cycles that start inside it (to half a joint tick, the
  // rounding of the cycles' grid).
  std::vector<TimeWindow> node_silent;    // the node sends nothing
  std::vector<JointWindow> joint_silent;  // the board sends nothing (it runs on)
  std::vector<BusBurst> bus_bursts;       // can_bus: the bus's loss and corruption (outside: the bus config's)
  // Per joint tick [from_s, until_s): the board's CAN controller is bus-off, it neither sends nor
  // receives (what arrives is lost to it) and its application sees JointInputs::bus_off.
  std::vector<JointWindow> bus_off;
  SensorFault encoder, torque;  // empty: none
};

struct ClosedLoopOptions {
  int plant_steps_per_tick = 1;
  int transport_delay_cycles = 1;  // direct: node cycles from a theta sample to the u computed from it (delivery_tick)
  bool ideal_sensors = false;
  double velocity_cutoff_hz = robot::kBoardVelocityCutoff_hz;
  std::uint64_t seed = 1;
  // The torque loop's B_theta: the config's, or (for comparisons) B itself (no torque feedback).
  bool torque_feedback = true;
  // Motor friction of the config; off to measure what the design model (29) predicts.
  bool motor_friction = true;
  // Over the simulated CAN bus instead of the ideal one (see above).
  bool can_bus = false;
  hal::sim::SimBusConfig bus{};
  double brake_engage_s = 0.02;  // a spring-applied holding brake's engage time (estimate)
  // The node is outside (a real interface): frames through external_tick (see above).
  bool external_node = false;
  // can_bus mode only: every frame on the simulated bus with its time (the start-up's at 0), as a
  // listener would log it (flexctl sim writes can.log from it).
  hal::sim::SimBus::Monitor bus_monitor;
  // Called when the boards power up (at construction and at every reset_at_rest),
  // before the start-up's frames reach bus_monitor: a listener's log starts again there, since
  // what the bus carried before belongs to boards that no longer exist.
  std::function<void()> bus_power_up;
  // The node's parameters of each of its cycles (k from 0 at the power-up: the
  // start-up's cycles, then one per cycle()), before it runs: what a replay into the node
  // needs beside the bus (flex/trace/node_inputs.hpp).
  std::function<void(std::uint64_t cycle, const control::ImpedanceParams& params)> node_params_monitor;
  // The torque-loop sets the simulated node writes to its boards at every start-up
  // (board_config's: the robot's, or B_theta = B without torque feedback), before it runs.
  std::function<void(const node::BoardConfigOptions& boards)> node_boards_monitor;
  // Each board's persistent configuration (joint 1-based), asked for when the boards
  // power up: its storage for saves (outliving the loop), and params replaced by the set it
  // saved, if any. Empty: the boards keep nothing (a save is refused).
  std::function<fw::ParamsStorage*(int joint, TorqueLoopParams& params)> board_storage;
  FaultPlan faults;  // checked at construction: every joint it names exists
  // The simulated node's control law (outliving the loop; api::RobotSession's run). Null: the
  // impedance law (control::compute) on params(), its data controller(). A given law that fails
  // at the start-up (throws, gives no number, or no u within the start-up's cycles) throws
  // nothing: the node ends there, the boards stay disabled, their brakes on, started() is false
  // and the node's stats say why.
  node::ControlLaw* law = nullptr;
  // Each board's identity at its power-up (the image its flash starts); empty:
  // virtual_board_identity.
  std::function<fw::BoardIdentity(int joint)> board_identity;
};

// What the node saw on the bus (either transport).
using NodeBusStats = node::NodeStats;


// The storage function (15) of the closed loop, split into its parts (J).
struct Energy {
  double link_kinetic = 0.0, motor_kinetic = 0.0, spring = 0.0, controller = 0.0, gravity = 0.0;
  double total() const { return link_kinetic + motor_kinetic + spring + controller + gravity; }
};

class ClosedLoop {
 public:
  ClosedLoop(const robot::Robot& robot, control::ImpedanceParams params, ClosedLoopOptions options);
  ClosedLoop(const ClosedLoop&) = delete;  // its law refers to its own parameters and data
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  // At rest in the static equilibrium of motor position theta: q = qbar(theta), the springs carry
  // gravity, the boards' filters primed, the law's first u in flight (the impedance law's:
  // gbar(theta)), after a start-up under the node's law (started()).
  void reset_at_rest(const model::VectorJ& theta);

  // Advances one node cycle (joint_rate / node_rate joint ticks).
  void cycle();

  void set_tip_force(sim::TipForce* force) { plant_side_.plant().set_tip_force(force); }
  control::ImpedanceParams& params() { return params_; }  // change between cycles

  double time_s() const { return plant_side_.time_s(); }
  const sim::Plant& plant() const { return plant_side_.plant(); }
  sim::Plant& plant() { return plant_side_.plant(); }
  const control::ControllerData& controller() const { return controller_; }
  const model::VectorJ& motor_torque() const { return plant_side_.motor_torque(); }
  const model::VectorJ& command() const { return boards_.command(); }
  // V of (15) at the current state (uses the controller's last evaluation of its potential at the
  // current theta: call after cycle()).
  Energy energy();
  bool faulted() const { return faulted_; }
  // The node's law from its next cycle (null: the impedance law on params()); a reset_at_rest after
  // it starts the robot up under it.
  void set_law(node::ControlLaw* law) { options_.law = law; }
  // The node's law: ClosedLoopOptions::law, or the impedance law on params().
  const node::ControlLaw& law() const {
    if (options_.law != nullptr) return *options_.law;
    return builtin_law_;
  }
  // The start-up ended with every joint enabled (false only with a given law that failed it).
  bool started() const { return started_; }
  // Ends the node's run: its next cycle disables every joint (node::NodeCore::finish) instead of
  // computing u; after cycles_to_deliver() cycles every board has the disable.
  void finish() { finishing_ = true; }
  int cycles_to_deliver() const { return options_.can_bus ? 1 : std::max(options_.transport_delay_cycles, 1); }

  // The boards, the bus (can_bus), what the node saw (faults: ClosedLoopOptions::faults).
  const fw::JointApp& board(int joint) const { return boards_.board(joint); }
  const hal::sim::SimBus& bus() const { return sim_bus(); }
  hal::sim::SimBus& bus() { return sim_bus(); }  // its monitors
  const NodeBusStats& node_stats() const { return node_->stats(); }
  // The ideal bus: frames of the boards the node's full receive queue dropped (the simulated bus
  // counts its own: bus().stats().dropped_rx_full).
  std::uint64_t ideal_bus_dropped() const { return ideal_bus_dropped_; }
  const protocol::FrameCounts& node_counts() const { return node_->counts(); }
  // The board's application is not running (its bootloader has the bus, VirtualBoardFlash): it
  // sends nothing until released.
  void hold_board_silent(int joint, bool held) { boards_.hold_silent(joint, held); }
  // The board of joint powers up again (its configuration, storage and identity
  // asked for anew; boot state, brake on), as after a reset into a new image.
  void reset_board(int joint);
  // Sends a control frame from the node (reset, enable ...) at the start of the next cycle.
  void send_control(protocol::ControlCommand command, int target = 0);
  // The node's recovery after a stop (node::NodeCore::restart): reset every joint, start again.
  bool restart_node() { return node_ && node_->restart(); }
  const node::NodeCore& node() const { return *node_; }
  // external_node mode: one joint tick. rx reach every board; the boards' frames go to tx (up to
  // max; returns how many). ticks_per_cycle() ticks make one node cycle.
  int external_tick(const protocol::CanFrame* rx, int count, protocol::CanFrame* tx, int max);
  int ticks_per_cycle() const { return ticks_per_cycle_; }
  // Called for every board tick with the board's inputs and the frames it got
  // before it runs (recording bit-exact vectors for the firmware tests); empty: none.
  using BoardTap = JointBoards::Tap;
  void set_board_tap(BoardTap tap) { boards_.set_tap(std::move(tap)); }
  double tick_s() const { return tick_s_; }

 private:
  void bus_cycle();
  void start_boards();
  void start_up(int delay);  // configuring, starting, enabled: outside the clock
  void node_cycle(const protocol::CanFrame* rx, int count, node::NodeCore::Output& out);
  void apply_fault_plan(double t0_s);  // the cycle's silences and the bus's probabilities
  void ideal_cycle();
  node::NodeCore::Output& outbox(std::uint64_t cycle);  // the node's frames of that cycle, in flight
  int delivery_tick() const;  // the tick of a cycle the node's due frames reach the boards in
  hal::sim::SimBus& sim_bus() const;  // throws std::logic_error on the ideal bus
  void deliver_to_node(const protocol::CanFrame& f);

  const robot::Robot& robot_;
  control::ImpedanceParams params_;
  ClosedLoopOptions options_;
  PlantSide plant_side_;
  JointBoards boards_;
  control::ControllerData controller_;
  int ticks_per_cycle_ = 3;
  double tick_s_ = 1.0 / 3000.0;
  model::VectorJ desired_inertia_;
  bool faulted_ = false, started_ = false, finishing_ = false;
  node::ImpedanceLaw builtin_law_;  // on params_ and controller_ (ClosedLoopOptions::law)
  // The node's frames of the last cycles, on their way to the boards (one slot a cycle, cycle %
  // size; on the ideal bus max(transport_delay_cycles, 1) slots), and the boards' frames for the
  // node's next cycle (ideal bus; a full queue drops and counts: ideal_bus_dropped()).
  std::vector<node::NodeCore::Output> in_flight_;
  std::vector<protocol::CanFrame> to_node_;
  std::uint64_t ideal_bus_dropped_ = 0;
  std::unique_ptr<hal::sim::SimBus> bus_;  // can_bus mode
  std::unique_ptr<node::NodeCore> node_;
  std::uint64_t external_ticks_ = 0;
  std::uint64_t node_cycles_ = 0;  // since the power-up (node_params_monitor)
};

}  // namespace flex::closedloop
