// A robot's set-up of its joint boards and of the node that drives them, from its ROBOT.yaml: what
// the simulator, flexctl node, the trace replays, the firmware's recorded vectors and flexctl
// design all configure, so that each runs the same numbers.
#pragma once

#include <cstdint>

#include "flex/control/impedance_controller.hpp"
#include "flex/design/damping.hpp"
#include "flex/firmware/joint_config.hpp"
#include "flex/node/node_core.hpp"
#include "flex/robot/robot.hpp"

namespace flex::robot {

// The boards' velocity estimate of theta' (a difference over one tick and a first-order low-pass):
// the estimator design of the torque loop, well below the 1.5 kHz Nyquist limit of 3 kHz.
inline constexpr double kBoardVelocityCutoff_hz = 600.0;

// The delays between a theta sample and the u computed from it, for the damping design's
// correction (design::LoopCorrection).
struct LoopDelays {
  int transport_delay_cycles = 1;  // node cycles (over CAN: one, the state's age and the wire)
  double velocity_cutoff_hz = kBoardVelocityCutoff_hz;
};

// The correction for these delays (zeros if params.loop_correction_mode is kNone).
design::LoopCorrection loop_correction_for(const Robot& robot, const control::ImpedanceParams& params, const LoopDelays& delays);

// The node's controller as it runs against boards over CAN (the default LoopDelays): the config's
// design, with the damping's delay correction if the config asks for it, condition (18) checked
// once, with the damping applied. Throws (design::DesignError, std::invalid_argument) if the
// config breaks a rule.
control::ImpedanceParams node_params(const Robot& robot);

// The parameter set of joint index j's board (0-based): the robot's torque loop (B_theta = B
// without torque feedback) and the supervision limits derived from the joint's ratings and
// sensors and the node's torque-rate limit: the |u| clamp, the rate limit, 1.5 x the rated speed,
// the safe stop's damping sqrt(K B_theta), the torque sensor's saturation, the encoder's jump and
// the motor residual's limit.
TorqueLoopParams board_params(const Robot& robot, int j, double torque_rate_limit_Nm_per_s, bool torque_feedback);

// The node's options for this robot on a bus of that format: its joints, and with
// configure_boards every board's parameter set (board_params) written to it and confirmed at
// start-up (what flexctl node does; its trace replays use the same).
node::NodeCoreOptions node_core_options(const Robot& robot, bool fd, bool configure_boards);

// A simulated board's identity (protocol::InfoPage): hardware kVirtual, the project's version, the
// unique id "VRTL" and the joint number.
fw::BoardIdentity virtual_board_identity(int joint);

struct BoardOptions {
  bool classic = false;          // classic CAN 2.0 frames instead of FD
  bool torque_feedback = true;   // false: B_theta = B (the comparison runs without torque feedback)
  double brake_engage_s = 0.02;  // a spring-applied holding brake's engage time (estimate)
  // The tick of each node cycle (counted from the board's power-up, modulo the cycle's ticks) its
  // state goes out in. 3: the second tick of every node cycle after the simulator's start-up.
  std::uint32_t state_phase_ticks = 3;
};

// The joint-board application's configuration of joint index j (0-based): its parameter set
// (board_params), one state frame a node cycle, the watchdog (three node cycles), heartbeats
// every 100 cycles, the brake. Throws std::invalid_argument if the board refuses it.
fw::JointAppConfig board_config(const Robot& robot, int j, double torque_rate_limit_Nm_per_s, const BoardOptions& options = {});

}  // namespace flex::robot
